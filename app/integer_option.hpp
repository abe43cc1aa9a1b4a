#pragma once
// Integer options read strictly: decimal digits only, in a stated range. CLI11's own conversion
// reads `0x10` as 16 and `010` as 8, wraps `-1` into an unsigned type and saturates on overflow.

#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdint>
#include <optional>
#include <string>
#include <system_error>

namespace curesim::app {

// The value of decimal `text` in [min, max] (min >= 0), or nothing.
inline std::optional<std::int64_t> ParseDecimal(const std::string& text, std::int64_t min,
                                                std::int64_t max) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return {};
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || value < min || value > max) {
    return {};
  }
  return value;
}

// A CLI11 check for ParseDecimal: "--jobs: '0' is not a decimal integer in [1, 4096]".
inline CLI::Validator DecimalInteger(std::int64_t min, std::int64_t max) {
  const std::string range = "[" + std::to_string(min) + ", " + std::to_string(max) + "]";
  return CLI::Validator(
      [min, max, range](std::string& text) -> std::string {
        if (ParseDecimal(text, min, max)) return "";
        return "'" + text + "' is not a decimal integer in " + range;
      },
      "INT in " + range);
}

}  // namespace curesim::app
