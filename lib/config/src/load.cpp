// The scenario file (load.hpp): loading with `--set` overrides, and the resolved scenario as YAML.
//
// Loading runs in four steps: the text is parsed into the document tree (document.hpp), which
// remembers where each node came from (file, or which `--set`, line, column) and keeps duplicate
// keys; each override is parsed the same way and inserted into that tree; then `Reader` walks
// `Scenario::Visit`, reading every field and collecting every problem, and `ValidateScenario` adds
// the cross-field rules (reader.hpp). `Writer` walks the same `Visit` to print the scenario.
#include "curesim/config/load.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "curesim/common/files.hpp"
#include "curesim/common/text.hpp"
#include "document.hpp"
#include "reader.hpp"

namespace curesim::config {

namespace {

// Shortest round-trip text, always with a decimal point, so that YAML 1.1 readers (PyYAML) also
// see a float: 12.0, 3.65e-07, 1.0e-09.
std::string YamlFloat(double value) {
  if (std::isnan(value)) return ".nan";
  if (std::isinf(value)) return value > 0 ? ".inf" : "-.inf";
  std::string text = common::ShortestText(value);
  if (text.find('.') == std::string::npos) {
    const std::size_t exponent = text.find('e');
    text.insert(exponent == std::string::npos ? text.size() : exponent, ".0");
  }
  return text;
}

// `key.path=value`: parses the value as YAML and puts it into the tree, creating mappings on the
// way (and replacing a non-mapping that stands in the way, which the reader then reports as such).
void ApplyOverride(const std::string& assignment, Node& root, Diagnostics& diagnostics) {
  const int source = diagnostics.AddSource("--set " + assignment);
  const std::size_t equals = assignment.find('=');
  if (equals == std::string::npos || equals == 0) {
    diagnostics.Add({source, 1, 1}, "",
                    equals == 0 ? "empty key; expected KEY=VALUE, e.g. setpoint.cure=0.7"
                                : "expected KEY=VALUE, e.g. setpoint.cure=0.7");
    return;
  }
  const std::string key_path = assignment.substr(0, equals);
  KeyParts keys;
  for (std::size_t start = 0;;) {
    const std::size_t dot = std::min(assignment.find('.', start), equals);
    const Origin at{source, 1, static_cast<int>(start) + 1};
    if (dot == start) {
      diagnostics.Add(at, "", "empty key in '" + key_path + "'");
      return;
    }
    keys.emplace_back(assignment.substr(start, dot - start), at);
    if (dot == equals) break;
    start = dot + 1;
  }

  const TextSource value_source{source, true, static_cast<int>(equals) + 1};
  const Origin value_at{source, 1, static_cast<int>(equals) + 2};
  const std::size_t errors_before = diagnostics.size();
  Node value =
      ParseDocument(assignment.substr(equals + 1), value_source, value_at, diagnostics, key_path);
  if (diagnostics.size() != errors_before) return;
  InsertOverride(keys, std::move(value), root);
}

// Emits every field in `Visit` order: block mappings, numbers as round-trip floats, lists of
// numbers in flow style, constant profiles as a plain number.
class Writer {
 public:
  explicit Writer(YamlEmitter& out) : out_(out) {}

  void String(const char* key, const std::string& value, const char*) {
    out_.Key(key);
    out_.Scalar(value);
  }
  void Seed(const char* key, std::int64_t value, const char*) {
    out_.Key(key);
    out_.Integer(value);
  }
  void Integer(const char* key, int value, int, int, const char*) {
    out_.Key(key);
    out_.Integer(value);
  }
  void Number(const char* key, double value, const Bounds&, const char*) {
    out_.Key(key);
    out_.Scalar(YamlFloat(value));
  }
  void Boolean(const char* key, bool value, const char*) {
    out_.Key(key);
    out_.Scalar(value ? "true" : "false");
  }

  template <class E>
  void Choice(const char* key, const E& value,
              std::initializer_list<std::pair<const char*, E>> choices, const char*) {
    for (const auto& [name, choice] : choices) {
      if (choice != value) continue;
      out_.Key(key);
      out_.Scalar(name);
    }
  }

  void Vector(const char* key, const std::vector<double>& value, const Bounds&, const char*) {
    out_.Key(key);
    Numbers(value);
  }

  void ProfileField(const char* key, const char* value_key, const Profile& profile, const Bounds&,
                    const char*, const PanelExtent&) {
    out_.Key(key);
    if (profile.x.empty() && profile.values.size() == 1) {
      out_.Scalar(YamlFloat(profile.values[0]));
      return;
    }
    out_.BeginMap();
    out_.Key("x");
    Numbers(profile.x);
    if (!profile.y.empty()) {
      out_.Key("y");
      Numbers(profile.y);
    }
    out_.Key(value_key);
    if (profile.y.empty()) {
      Numbers(profile.values);
    } else {  // one flow sequence per row
      out_.BeginSequence();
      const std::span<const double> values(profile.values);
      const std::size_t columns = profile.x.size();
      for (std::size_t start = 0; columns > 0 && start + columns <= values.size();
           start += columns) {
        Numbers(values.subspan(start, columns));
      }
      out_.EndSequence();
    }
    out_.EndMap();
  }

  template <class T>
  void Section(const char* key, T& section) {
    out_.Key(key);
    out_.BeginMap();
    section.Visit(*this);
    out_.EndMap();
  }

  // Written in full: the resolved model, whatever the file omitted.
  void ModelSection(const char* key, ModelConfig& model, const MaterialConfig&,
                    const SourceConfig&) {
    Section(key, model);
  }

 private:
  void Numbers(std::span<const double> values) {
    out_.BeginFlowSequence();
    for (double v : values) out_.Scalar(YamlFloat(v));
    out_.EndSequence();
  }

  YamlEmitter& out_;
};

// What an empty document means: for text (tests, tools) the defaults; for a file named on the
// command line an error, since an empty or truncated file most likely is not what was meant.
enum class EmptyFile { kDefaults, kError };

Scenario LoadScenario(const std::string& text, const std::string& file_name,
                      const std::vector<Override>& overrides, EmptyFile empty) {
  Diagnostics diagnostics(file_name);
  Node root = ParseDocument(text, TextSource{}, Origin{0, 1, 1}, diagnostics, "");
  if (!diagnostics.empty()) throw InputError(diagnostics.Sorted());  // no tree to check
  if (root.kind == Node::Kind::kNull && empty == EmptyFile::kError) {
    diagnostics.Add(Origin{0, 1, 1}, "", "scenario " + file_name + " is empty");
    throw InputError(diagnostics.Sorted());
  }
  if (root.kind != Node::Kind::kMapping) {
    if (root.kind != Node::Kind::kNull) {
      diagnostics.Add(root.origin, "", "expected a mapping of keys, got " + Describe(root));
    }
    root = Node{};
    root.kind = Node::Kind::kMapping;
  }
  for (const Override& override_ : overrides)
    ApplyOverride(override_.assignment, root, diagnostics);

  Scenario scenario = ReadScenarioTree(root, diagnostics);
  if (!diagnostics.empty()) throw InputError(diagnostics.Sorted());
  return scenario;
}

}  // namespace

Scenario LoadScenarioText(const std::string& text, const std::string& file_name,
                          const std::vector<Override>& overrides) {
  return LoadScenario(text, file_name, overrides, EmptyFile::kDefaults);
}

Scenario LoadScenarioFile(const std::string& path, const std::vector<Override>& overrides) {
  return LoadScenario(common::ReadInputFile(path, "scenario file"), path, overrides,
                      EmptyFile::kError);
}

std::string ScenarioToYaml(const Scenario& scenario) {
  Scenario copy = scenario;  // Visit is non-const: the same list serves reading and writing
  YamlEmitter out;
  Writer writer(out);
  out.BeginMap();
  copy.Visit(writer);
  out.EndMap();
  return out.Text() + "\n";
}

}  // namespace curesim::config
