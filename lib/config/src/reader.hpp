#pragma once
// Reading typed values out of the document tree, strictly: `Reader` visits the fields an aggregate
// lists in its `Visit` (scenario.hpp) and reads each from one mapping, and the free functions read
// one value for the formats that are not aggregates (the tolerance and sweep files). A value is
// assigned only when valid; every problem goes to the diagnostics with the node's position.

#include <cstdint>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "curesim/config/scenario.hpp"
#include "document.hpp"

namespace curesim::config {

// A number within `bounds`: "expected a number", "must be a finite number", "must be > 0", ...
std::optional<double> ReadNumber(const Node& node, const std::string& key_path,
                                 const Bounds& bounds, Diagnostics& diagnostics);

// The number written as `text` (the scenario's YAML 1.2 core-schema float grammar) within
// `bounds`; otherwise nothing, and `problem` says why ("expected a number, got 'x'", "= .inf must
// be a finite number", "= -1 must be > 0").
std::optional<double> ParseNumberText(std::string_view text, const Bounds& bounds,
                                      std::string& problem);

// A decimal integer in [min, max].
std::optional<std::int64_t> ReadInteger(const Node& node, const std::string& key_path,
                                        std::int64_t min, std::int64_t max,
                                        Diagnostics& diagnostics);

// A scalar's text, quoted or not.
std::optional<std::string> ReadString(const Node& node, const std::string& key_path,
                                      Diagnostics& diagnostics);

struct ReadContext {
  Diagnostics& diagnostics;
  std::map<std::string, Origin> given;  // key path -> position of the value written for it
};

// Reads one mapping of the document into the fields its `Visit` lists. A field's value is assigned
// only when valid, so a bad value leaves the default (and a diagnostic). `Finish` reports the keys
// that no field asked for.
class Reader {
 public:
  Reader(const Node& mapping, std::string prefix, ReadContext& context);

  void String(const char* key, std::string& value, const char* description);
  void Seed(const char* key, std::int64_t& value, const char* description);
  void Integer(const char* key, int& value, int min, int max, const char* description);
  void Number(const char* key, double& value, const Bounds& bounds, const char* description);
  void Boolean(const char* key, bool& value, const char* description);

  template <class E>
  void Choice(const char* key, E& value, std::initializer_list<std::pair<const char*, E>> choices,
              const char* /*description*/) {
    const Node* node = Take(key);
    if (node == nullptr) return;
    std::string names;
    for (const auto& [name, choice] : choices) {
      if (node->kind == Node::Kind::kScalar && node->text == name) {
        value = choice;
        return;
      }
      names += (names.empty() ? "" : ", ") + std::string(name);
    }
    Report(node->origin, Path(key),
           node->kind == Node::Kind::kScalar
               ? "= " + node->text + " must be one of: " + names
               : "expected one of: " + names + ", got " + Describe(*node));
  }

  void Vector(const char* key, std::vector<double>& value, const Bounds& bounds,
              const char* description);
  // A number, a table, a map, or an image laid over `extent` (absorption_image.hpp).
  void ProfileField(const char* key, const char* value_key, Profile& profile, const Bounds& bounds,
                    const char* description, const PanelExtent& extent);

  template <class T>
  void Section(const char* key, T& section) {
    const Node* node = Take(key);
    if (node == nullptr || node->kind == Node::Kind::kNull) return;  // absent or empty: defaults
    if (node->kind != Node::Kind::kMapping) {
      Report(node->origin, Path(key), "expected a mapping, got " + Describe(*node));
      return;
    }
    Reader reader(*node, Path(key), context_);
    section.Visit(reader);
    reader.Finish();
  }

  // The model's section starts from the truth, so that a key it omits equals the truth's.
  void ModelSection(const char* key, ModelConfig& model, const MaterialConfig& material,
                    const SourceConfig& source) {
    model.material = material;
    model.source = source;
    Section(key, model);
  }

  void Finish();

 private:
  std::string Path(std::string_view key) const { return JoinPath(prefix_, key); }
  void Report(const Origin& at, std::string key_path, std::string message);
  bool Has(std::string_view key) const;
  // The value written for `key` (its first occurrence), or nullptr; marks the key as known.
  const Node* Take(std::string_view key);
  // Assigns `value` and returns true when `key` holds a valid list of numbers.
  bool ReadVector(const char* key, std::vector<double>& value, const Bounds& bounds);
  // Assigns `value`, row after row, when `key` holds a valid list of equally long lists of
  // numbers.
  bool ReadRows(const char* key, std::vector<double>& value, const Bounds& bounds);
  // Appends the numbers of the sequence `sequence` (at `path`) to `out`, reporting each bad item;
  // true when every item is a number within `bounds`.
  bool AppendNumbers(const Node& sequence, const std::string& path, const Bounds& bounds,
                     std::vector<double>& out);

  std::string prefix_;
  ReadContext& context_;
  std::vector<const Entry*> entries_;  // first occurrences of plain keys
  std::vector<bool> used_;
  std::vector<std::string_view> known_;
};

// Reads the scenario of a document tree (file and overrides merged) and checks the cross-field
// rules (`ValidateScenario`); every problem goes to `diagnostics`.
Scenario ReadScenarioTree(const Node& root, Diagnostics& diagnostics);

}  // namespace curesim::config
