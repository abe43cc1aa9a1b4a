// libFuzzer target: arbitrary bytes as a scenario file. Any input must end in a Scenario or an
// InputError, quickly and in bounded memory; anything else (a crash, a hang, another exception, a
// sanitizer report) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "curesim/config/load.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const curesim::config::Scenario scenario = curesim::config::LoadScenarioText(text, "fuzz.yaml");
    (void)curesim::config::ScenarioToYaml(scenario);
  } catch (const curesim::common::InputError&) {
  }
  return 0;
}
