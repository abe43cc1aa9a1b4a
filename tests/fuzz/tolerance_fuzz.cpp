// libFuzzer target: arbitrary bytes as a tolerance file of `curesim compare`. Any input must end
// in a table or an InputError (see scenario_fuzz.cpp).
#include <cstddef>
#include <cstdint>
#include <string>

#include "curesim/common/errors.hpp"
#include "curesim/config/tolerances.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)curesim::config::LoadToleranceText(text, "fuzz-tolerances.yaml");
  } catch (const curesim::common::InputError&) {
  }
  return 0;
}
