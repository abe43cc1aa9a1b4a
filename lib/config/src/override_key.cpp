// Override keys of sweep files (override_key.hpp).
#include "override_key.hpp"

#include <algorithm>
#include <cstddef>

namespace curesim::config {

std::optional<OverrideKey> ReadOverrideKey(const Entry& entry, const std::string& where,
                                           Diagnostics& diagnostics) {
  const std::string& key = entry.key;
  const auto fail = [&](const std::string& message) {
    diagnostics.Add(entry.key_origin, where, "'" + key + "': " + message);
    return std::nullopt;
  };
  if (key.empty()) return fail("empty key; expected a dotted scenario key, e.g. setpoint.cure");
  if (key.find_first_of("= \t") != std::string::npos) {
    return fail("a dotted scenario key cannot contain '=' or blanks");
  }
  if (key == "seed") return fail("the seed of each run is given by 'seeds' (a top-level key)");
  // What a run's file holds (output.level, output.frames) is a key like any other; where it goes
  // is the sweep's.
  if (key == "output" || key == "output.path" || key.starts_with("output.path.")) {
    return fail("each run's file is DIR/<run id>.h5 (curesim sweep -o DIR); it cannot be set");
  }
  OverrideKey out{key, entry.key_origin, {}};
  for (std::size_t start = 0;;) {
    const std::size_t dot = std::min(key.find('.', start), key.size());
    if (dot == start) return fail("empty part in the dotted key");
    out.parts.emplace_back(key.substr(start, dot - start),
                           Origin{entry.key_origin.source, entry.key_origin.line,
                                  entry.key_origin.column + static_cast<int>(start)});
    if (dot == key.size()) break;
    start = dot + 1;
  }
  return out;
}

}  // namespace curesim::config
