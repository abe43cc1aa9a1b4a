#pragma once
// Helpers for the scenario-loading tests: a field-by-field view of a Scenario that does not go
// through ScenarioToYaml (so round-trip tests compare with an independent printer), and the text
// of the InputError a load throws.
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include "curesim/config/load.hpp"
#include "curesim/config/scenario.hpp"
#include "curesim/config/tolerances.hpp"

namespace curesim::testing {

using FlatScenario = std::vector<std::pair<std::string, std::string>>;

// Every field as (dotted key path, value); doubles as hex floats, so equal text is equal bits.
class Flattener {
 public:
  static FlatScenario Of(const config::Scenario& scenario) {
    config::Scenario copy = scenario;
    Flattener flattener("");
    copy.Visit(flattener);
    return flattener.fields_;
  }

  void String(const char* key, const std::string& value, const char*) { Add(key, value); }
  void Seed(const char* key, std::int64_t value, const char*) { Add(key, std::to_string(value)); }
  void Integer(const char* key, int value, int, int, const char*) {
    Add(key, std::to_string(value));
  }
  void Number(const char* key, double value, const config::Bounds&, const char*) {
    Add(key, Hex(value));
  }
  void Boolean(const char* key, bool value, const char*) { Add(key, value ? "true" : "false"); }
  template <class E>
  void Choice(const char* key, E value, std::initializer_list<std::pair<const char*, E>>,
              const char*) {
    Add(key, std::to_string(static_cast<int>(value)));
  }
  void Vector(const char* key, const std::vector<double>& values, const config::Bounds&,
              const char*) {
    Add(key, Hex(values));
  }
  void ProfileField(const char* key, const char*, const config::Profile& profile,
                    const config::Bounds&, const char*, const config::PanelExtent&) {
    Add(std::string(key) + ".x", Hex(profile.x));
    Add(std::string(key) + ".values", Hex(profile.values));
    Add(std::string(key) + ".y", Hex(profile.y));
  }
  template <class T>
  void Section(const char* key, T& section) {
    Flattener child(Path(key));
    section.Visit(child);
    fields_.insert(fields_.end(), child.fields_.begin(), child.fields_.end());
  }
  void ModelSection(const char* key, config::ModelConfig& model, const config::MaterialConfig&,
                    const config::SourceConfig&) {
    Section(key, model);
  }

 private:
  explicit Flattener(std::string prefix) : prefix_(std::move(prefix)) {}

  std::string Path(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }
  void Add(const std::string& key, std::string value) {
    fields_.emplace_back(Path(key), std::move(value));
  }
  static std::string Hex(double value) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%a", value);
    return buffer;
  }
  static std::string Hex(const std::vector<double>& values) {
    std::string out = "[";
    for (double v : values) out += (out.size() > 1 ? ", " : "") + Hex(v);
    return out + "]";
  }

  std::string prefix_;
  FlatScenario fields_;
};

inline FlatScenario Flatten(const config::Scenario& scenario) { return Flattener::Of(scenario); }

// The formatted diagnostics LoadScenarioText throws for `text` (file name "s.yaml"), or
// "(no error)" when it loads.
inline std::string LoadErrors(const std::string& text,
                              const std::vector<config::Override>& overrides = {}) {
  try {
    config::LoadScenarioText(text, "s.yaml", overrides);
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// The same for a single override applied to `text`.
inline std::string OverrideErrors(const std::string& assignment, const std::string& text = "") {
  return LoadErrors(text, {config::Override{assignment}});
}

// A path inside the source tree.
// The loader's message for a tolerance file's text, or "(no error)".
inline std::string ToleranceErrors(const std::string& text) {
  try {
    config::LoadToleranceText(text, "t.yaml");
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

inline std::string SourcePath(const std::string& relative) {
  return std::string(CURESIM_SOURCE_DIR) + "/" + relative;
}

}  // namespace curesim::testing
