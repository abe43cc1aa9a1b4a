// libFuzzer target: arbitrary bytes as one `--set` assignment on a valid scenario. Any input must
// end in a Scenario or an InputError (see scenario_fuzz.cpp).
#include <cstddef>
#include <cstdint>
#include <string>

#include "curesim/config/load.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string assignment(reinterpret_cast<const char*>(data), size);
  try {
    (void)curesim::config::LoadScenarioText("name: fuzz\n", "fuzz.yaml", {{assignment}});
  } catch (const curesim::common::InputError&) {
  }
  return 0;
}
