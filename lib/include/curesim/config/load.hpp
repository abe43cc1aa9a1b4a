#pragma once
// Strict loading of a scenario file, with `--set key.path=value` overrides.
//
// Every problem is collected (unknown keys with the nearest valid key suggested, duplicate keys,
// wrong types, non-finite numbers, out-of-range values, cross-field rules) and reported at once as
// `FILE:LINE:COL: key.path: message`. Keys omitted from the file keep the defaults of `Scenario`
// (the values of configs/default.yaml).

#include <stdexcept>
#include <string>
#include <vector>

#include "curesim/config/scenario.hpp"

namespace curesim::config {

// One diagnostic. `line` and `column` are 1-based; 0 when no position is known (a default value).
struct Diagnostic {
  std::string file;
  int line = 0;
  int column = 0;
  std::string key_path;
  std::string message;

  // `FILE:LINE:COL: key.path: message` (position omitted when unknown). A message about a value
  // starts with `= value` and follows the key path after a space instead of a colon:
  // `s.yaml:3:17: actuator.velocity_max = -1 must be > 0`.
  std::string Format() const;
};

// Bad input: the CLI maps it to exit code 2.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

// An override `key.path=value`; the value is parsed as YAML (`0.7`, `[1, 0.6, 1]`, `mpc`).
struct Override {
  std::string assignment;
};

// Loads `path`, applies the overrides in order, validates everything. Throws InputError.
Scenario LoadScenarioFile(const std::string& path, const std::vector<Override>& overrides = {});

// Same, from text; `file_name` is used in diagnostics only.
Scenario LoadScenarioText(const std::string& text, const std::string& file_name,
                          const std::vector<Override>& overrides = {});

// The complete resolved scenario as YAML (every key, defaults filled in). Loading this text again
// gives back an equal scenario.
std::string ScenarioToYaml(const Scenario& scenario);

}  // namespace curesim::config
