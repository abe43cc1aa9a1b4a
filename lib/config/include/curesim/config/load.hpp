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

#include "curesim/common/errors.hpp"
#include "curesim/config/scenario.hpp"

namespace curesim::config {

using common::Diagnostic;
using common::InputError;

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
