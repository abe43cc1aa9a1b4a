// Strict scenario loading and the resolved scenario as YAML, and the tolerance file of
// `curesim compare` (tolerances.hpp) and the sweep file of `curesim sweep` (sweep_file.hpp), read
// with the same strict machinery; the only file that includes yaml-cpp.
//
// Loading runs in four steps: yaml-cpp parses the text; the result is copied into a small document
// tree that remembers where each node came from (file, or which `--set`, line, column) and keeps
// duplicate keys; each override is parsed the same way and inserted into that tree; then `Reader`
// walks `Scenario::Visit`, reading every field and collecting every problem, and `ValidateScenario`
// adds the cross-field rules. `Writer` walks the same `Visit` to print the scenario.
#include "curesim/config/load.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "curesim/common/files.hpp"
#include "curesim/common/text.hpp"
#include "curesim/config/sweep_file.hpp"
#include "curesim/config/tolerances.hpp"

namespace curesim::config {

namespace {

// ---------------------------------------------------------------------------------------------
// Numbers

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

enum class Parsed { kOk, kNotANumber, kNotFinite, kOutOfRange };

// YAML 1.2 core-schema floats: [-+](digits[.digits] | .digits)[e[-+]digits], .inf, .nan.
Parsed ParseFloat(std::string_view text, double& value) {
  const std::string_view unsigned_text =
      !text.empty() && (text[0] == '+' || text[0] == '-') ? text.substr(1) : text;
  for (std::string_view special : {".inf", ".Inf", ".INF", ".nan", ".NaN", ".NAN"}) {
    if (unsigned_text == special) return Parsed::kNotFinite;
  }
  if (unsigned_text.empty() ||
      !(std::isdigit(static_cast<unsigned char>(unsigned_text[0])) || unsigned_text[0] == '.')) {
    return Parsed::kNotANumber;
  }
  const std::string_view digits = text[0] == '+' ? unsigned_text : text;  // from_chars takes no '+'
  const char* end = digits.data() + digits.size();
  const auto [ptr, error] = std::from_chars(digits.data(), end, value);
  if (ptr != end) return Parsed::kNotANumber;
  if (error == std::errc::result_out_of_range) return Parsed::kOutOfRange;
  if (error != std::errc()) return Parsed::kNotANumber;
  return std::isfinite(value) ? Parsed::kOk : Parsed::kNotFinite;
}

// Decimal integers: [-+]digits.
Parsed ParseInteger(std::string_view text, std::int64_t& value) {
  const std::string_view unsigned_text =
      !text.empty() && (text[0] == '+' || text[0] == '-') ? text.substr(1) : text;
  const auto is_digit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
  if (unsigned_text.empty() || !std::all_of(unsigned_text.begin(), unsigned_text.end(), is_digit)) {
    return Parsed::kNotANumber;
  }
  const std::string_view digits = text[0] == '+' ? unsigned_text : text;  // from_chars takes no '+'
  const auto [ptr, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (error == std::errc::result_out_of_range) return Parsed::kOutOfRange;
  return error == std::errc() ? Parsed::kOk : Parsed::kNotANumber;
}

bool Within(double value, const Bounds& b) {
  const bool above_lo = b.lo_open ? value > b.lo : value >= b.lo;
  const bool below_hi = b.hi_open ? value < b.hi : value <= b.hi;
  return above_lo && below_hi;
}

// "> 0", ">= 0", "in (0, 1]".
std::string DescribeBounds(const Bounds& b) {
  const bool has_lo = std::isfinite(b.lo);
  const bool has_hi = std::isfinite(b.hi);
  if (has_lo && has_hi) {
    return std::string("in ") + (b.lo_open ? "(" : "[") + common::ShortestText(b.lo) + ", " +
           common::ShortestText(b.hi) + (b.hi_open ? ")" : "]");
  }
  if (has_lo) return (b.lo_open ? "> " : ">= ") + common::ShortestText(b.lo);
  if (has_hi) return (b.hi_open ? "< " : "<= ") + common::ShortestText(b.hi);
  return "finite";
}

// ---------------------------------------------------------------------------------------------
// Document tree with positions

// Where a node was written: a source (0 = the file, then one per `--set`), 1-based line and column.
// Line 0 means no position.
struct Origin {
  int source = 0;
  int line = 0;
  int column = 0;
};

struct Entry;

// A copy of the yaml-cpp tree that keeps positions, duplicate keys and plain/quoted scalars, and
// can be edited (overrides).
struct Node {
  enum class Kind { kNull, kScalar, kSequence, kMapping };
  Kind kind = Kind::kNull;
  std::string text;    // scalar text
  bool plain = false;  // a scalar without quotes or tag: only these can be numbers or booleans
  Origin origin;
  std::vector<Node> items;     // sequence
  std::vector<Entry> entries;  // mapping, in file order, duplicates included
};

struct Entry {
  std::string key;
  bool key_is_scalar = true;
  Origin key_origin;
  Node value;
};

// How yaml-cpp marks map to positions: file text directly; an override's value text sits on line 1
// of its `--set` string, after `KEY=`.
struct TextSource {
  int source = 0;
  bool override_value = false;
  int column_offset = 0;  // 0-based column of the value text in the override string

  Origin At(const YAML::Mark& mark, const Origin& fallback) const {
    if (mark.is_null()) return fallback;
    if (override_value) return {source, 1, column_offset + mark.pos + 1};
    return {source, mark.line + 1, mark.column + 1};
  }
};

Node Convert(const YAML::Node& yaml, const TextSource& src, const Origin& fallback) {
  Node node;
  node.origin = src.At(yaml.Mark(), fallback);
  switch (yaml.Type()) {
    case YAML::NodeType::Scalar:
      node.kind = Node::Kind::kScalar;
      node.text = yaml.Scalar();
      node.plain = yaml.Tag() == "?";
      break;
    case YAML::NodeType::Sequence:
      node.kind = Node::Kind::kSequence;
      for (const YAML::Node& item : yaml) node.items.push_back(Convert(item, src, node.origin));
      break;
    case YAML::NodeType::Map:
      node.kind = Node::Kind::kMapping;
      for (const auto& pair : yaml) {
        Entry entry;
        entry.key_origin = src.At(pair.first.Mark(), node.origin);
        entry.key_is_scalar = pair.first.IsScalar();
        if (entry.key_is_scalar) entry.key = pair.first.Scalar();
        entry.value = Convert(pair.second, src, entry.key_origin);
        // yaml-cpp places an empty value (`key:` at the end of a line) at the next token.
        if (entry.value.kind == Node::Kind::kNull &&
            pair.second.Mark().line != pair.first.Mark().line) {
          entry.value.origin = entry.key_origin;
        }
        node.entries.push_back(std::move(entry));
      }
      break;
    default:  // Null, Undefined
      break;
  }
  return node;
}

// For messages: "null", "a sequence", "a mapping", 'abc', or the string "abc".
std::string Describe(const Node& node) {
  switch (node.kind) {
    case Node::Kind::kNull:
      return "null";
    case Node::Kind::kSequence:
      return "a sequence";
    case Node::Kind::kMapping:
      return "a mapping";
    case Node::Kind::kScalar:
      break;
  }
  return node.plain ? "'" + node.text + "'" : "the string \"" + node.text + "\"";
}

Entry* FindEntry(Node& mapping, std::string_view key) {
  for (Entry& entry : mapping.entries) {
    if (entry.key_is_scalar && entry.key == key) return &entry;
  }
  return nullptr;
}

// ---------------------------------------------------------------------------------------------
// Diagnostics

class Diagnostics {
 public:
  explicit Diagnostics(std::string file) { sources_.push_back(std::move(file)); }

  int AddSource(std::string name) {
    sources_.push_back(std::move(name));
    return static_cast<int>(sources_.size()) - 1;
  }

  void Add(const Origin& at, std::string key_path, std::string message) {
    entries_.push_back(
        {at, {sources_[at.source], at.line, at.column, std::move(key_path), std::move(message)}});
  }

  bool empty() const { return entries_.empty(); }
  std::size_t size() const { return entries_.size(); }

  // Whether a diagnostic concerns `key_path` or something inside it (`key_path.x`, `key_path[2]`).
  bool Covers(const std::string& key_path) const {
    return std::any_of(entries_.begin(), entries_.end(), [&](const auto& e) {
      const std::string& path = e.second.key_path;
      return path.starts_with(key_path) &&
             (path.size() == key_path.size() || path[key_path.size()] == '.' ||
              path[key_path.size()] == '[');
    });
  }

  // In reading order: the file top to bottom, then each override, then those without position.
  std::vector<Diagnostic> Sorted() const {
    auto sorted = entries_;
    std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) {
      return SortKey(a.first) < SortKey(b.first);
    });
    std::vector<Diagnostic> out;
    for (auto& entry : sorted) out.push_back(std::move(entry.second));
    return out;
  }

 private:
  static std::tuple<bool, int, int, int> SortKey(const Origin& o) {
    return {o.line == 0, o.source, o.line, o.column};
  }

  std::vector<std::string> sources_;
  std::vector<std::pair<Origin, Diagnostic>> entries_;
};

// Optimal-string-alignment distance: insertions, deletions, substitutions, adjacent swaps.
std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

std::string UnknownKeyMessage(std::string_view key, const std::vector<std::string_view>& known) {
  std::string_view best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (std::string_view candidate : known) {
    const std::size_t distance = EditDistance(key, candidate);
    if (distance < best_distance) {
      best = candidate;
      best_distance = distance;
    }
  }
  if (best_distance <= 2 && best_distance < key.size()) {
    return "unknown key; did you mean '" + std::string(best) + "'?";
  }
  std::string list;
  for (std::string_view candidate : known)
    list += (list.empty() ? "" : ", ") + std::string(candidate);
  return "unknown key; expected one of: " + list;
}

std::string JoinPath(const std::string& prefix, std::string_view key) {
  return prefix.empty() ? std::string(key) : prefix + "." + std::string(key);
}

// ---------------------------------------------------------------------------------------------
// Reading: a visitor over Scenario::Visit

struct ReadContext {
  Diagnostics& diagnostics;
  std::map<std::string, Origin> given;  // key path -> position of the value written for it
};

// Reads one mapping of the document into the fields its `Visit` lists. A field's value is assigned
// only when valid, so a bad value leaves the default (and a diagnostic). `Finish` reports the keys
// that no field asked for.
class Reader {
 public:
  Reader(const Node& mapping, std::string prefix, ReadContext& context)
      : mapping_(mapping),
        prefix_(std::move(prefix)),
        context_(context),
        used_(mapping.entries.size(), false) {
    const auto& entries = mapping_.entries;
    for (std::size_t i = 0; i < entries.size(); ++i) {
      if (!entries[i].key_is_scalar) {
        Report(entries[i].key_origin, prefix_, "keys must be plain strings");
        used_[i] = true;
        continue;
      }
      for (std::size_t j = 0; j < i; ++j) {
        if (entries[j].key_is_scalar && entries[j].key == entries[i].key) {
          Report(entries[i].key_origin, Path(entries[i].key),
                 "duplicate key; first given at line " +
                     std::to_string(entries[j].key_origin.line) + ", column " +
                     std::to_string(entries[j].key_origin.column));
          used_[i] = true;
          break;
        }
      }
    }
  }

  void String(const char* key, std::string& value, const char* /*description*/) {
    const Node* node = Take(key);
    if (node == nullptr) return;
    if (node->kind != Node::Kind::kScalar) {
      Report(node->origin, Path(key), "expected a string, got " + Describe(*node));
      return;
    }
    value = node->text;
  }

  void Seed(const char* key, std::int64_t& value, const char* /*description*/) {
    const Node* node = Take(key);
    if (node == nullptr) return;
    if (const auto read =
            ReadInteger(*node, Path(key), 0, std::numeric_limits<std::int64_t>::max())) {
      value = *read;
    }
  }

  void Integer(const char* key, int& value, int min, int max, const char* /*description*/) {
    const Node* node = Take(key);
    if (node == nullptr) return;
    if (const auto read = ReadInteger(*node, Path(key), min, max)) value = static_cast<int>(*read);
  }

  void Number(const char* key, double& value, const Bounds& bounds, const char* /*description*/) {
    const Node* node = Take(key);
    if (node == nullptr) return;
    if (const auto read = ReadNumber(*node, Path(key), bounds)) value = *read;
  }

  void Boolean(const char* key, bool& value, const char* /*description*/) {
    const Node* node = Take(key);
    if (node == nullptr) return;
    const bool scalar = node->kind == Node::Kind::kScalar && node->plain;
    if (scalar && (node->text == "true" || node->text == "True" || node->text == "TRUE")) {
      value = true;
    } else if (scalar &&
               (node->text == "false" || node->text == "False" || node->text == "FALSE")) {
      value = false;
    } else {
      Report(node->origin, Path(key), "expected true or false, got " + Describe(*node));
    }
  }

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
              const char* /*description*/) {
    ReadVector(key, value, bounds);
  }

  void ProfileField(const char* key, const char* value_key, Profile& profile, const Bounds& bounds,
                    const char* /*description*/) {
    const Node* node = Take(key);
    if (node == nullptr) return;
    const std::string path = Path(key);
    if (node->kind == Node::Kind::kScalar) {
      if (const auto read = ReadNumber(*node, path, bounds)) profile = {{}, {*read}};
      return;
    }
    if (node->kind != Node::Kind::kMapping) {
      Report(node->origin, path,
             "expected a number or a table {x: [...], " + std::string(value_key) +
                 ": [...]}, got " + Describe(*node));
      return;
    }
    // Lengths and ordering are cross-field rules, checked by ValidateScenario.
    Reader table(*node, path, context_);
    Profile read;
    const bool x_ok = table.ReadVector("x", read.x, Any());
    const bool values_ok = table.ReadVector(value_key, read.values, bounds);
    table.Finish();
    for (const char* required : {"x", value_key}) {
      if (!table.Has(required)) {
        Report(node->origin, path,
               "missing key '" + std::string(required) + "'; a table needs both 'x' and '" +
                   value_key + "'");
      }
    }
    if (x_ok && values_ok) profile = std::move(read);
  }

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

  void Finish() {
    for (std::size_t i = 0; i < used_.size(); ++i) {
      if (used_[i]) continue;
      const Entry& entry = mapping_.entries[i];
      Report(entry.key_origin, Path(entry.key), UnknownKeyMessage(entry.key, known_));
    }
  }

 private:
  std::string Path(std::string_view key) const { return JoinPath(prefix_, key); }

  void Report(const Origin& at, std::string key_path, std::string message) {
    context_.diagnostics.Add(at, std::move(key_path), std::move(message));
  }

  bool Has(std::string_view key) const {
    return std::any_of(mapping_.entries.begin(), mapping_.entries.end(),
                       [&](const Entry& e) { return e.key_is_scalar && e.key == key; });
  }

  // The value written for `key` (its first occurrence), or nullptr; marks the key as known.
  const Node* Take(std::string_view key) {
    known_.push_back(key);
    const auto& entries = mapping_.entries;
    for (std::size_t i = 0; i < entries.size(); ++i) {
      if (entries[i].key_is_scalar && entries[i].key == key) {
        used_[i] = true;
        context_.given[Path(key)] = entries[i].value.origin;
        return &entries[i].value;
      }
    }
    return nullptr;
  }

  std::optional<double> ReadNumber(const Node& node, const std::string& path,
                                   const Bounds& bounds) {
    double value = 0.0;
    const Parsed parsed = node.kind == Node::Kind::kScalar && node.plain
                              ? ParseFloat(node.text, value)
                              : Parsed::kNotANumber;
    switch (parsed) {
      case Parsed::kNotANumber:
        Report(node.origin, path, "expected a number, got " + Describe(node));
        return std::nullopt;
      case Parsed::kNotFinite:
        Report(node.origin, path, "= " + node.text + " must be a finite number");
        return std::nullopt;
      case Parsed::kOutOfRange:
        Report(node.origin, path, "= " + node.text + " is outside the range of a double");
        return std::nullopt;
      case Parsed::kOk:
        break;
    }
    if (!Within(value, bounds)) {
      Report(node.origin, path, "= " + node.text + " must be " + DescribeBounds(bounds));
      return std::nullopt;
    }
    return value;
  }

  std::optional<std::int64_t> ReadInteger(const Node& node, const std::string& path,
                                          std::int64_t min, std::int64_t max) {
    std::int64_t value = 0;
    const Parsed parsed = node.kind == Node::Kind::kScalar && node.plain
                              ? ParseInteger(node.text, value)
                              : Parsed::kNotANumber;
    if (parsed == Parsed::kNotANumber) {
      Report(node.origin, path, "expected an integer, got " + Describe(node));
      return std::nullopt;
    }
    if (parsed == Parsed::kOutOfRange) {
      Report(node.origin, path, "= " + node.text + " does not fit in a 64-bit integer");
      return std::nullopt;
    }
    if (value < min || value > max) {
      const std::string range =
          max == std::numeric_limits<std::int64_t>::max()
              ? ">= " + std::to_string(min)
              : "in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
      Report(node.origin, path, "= " + node.text + " must be " + range);
      return std::nullopt;
    }
    return value;
  }

  // Assigns `value` and returns true when `key` holds a valid list of numbers.
  bool ReadVector(const char* key, std::vector<double>& value, const Bounds& bounds) {
    const Node* node = Take(key);
    if (node == nullptr) return false;
    const std::string path = Path(key);
    if (node->kind != Node::Kind::kSequence) {
      Report(node->origin, path, "expected a sequence of numbers, got " + Describe(*node));
      return false;
    }
    std::vector<double> read;
    bool ok = true;
    for (std::size_t i = 0; i < node->items.size(); ++i) {
      const std::string item_path = path + "[" + std::to_string(i) + "]";
      context_.given[item_path] = node->items[i].origin;
      const auto item = ReadNumber(node->items[i], item_path, bounds);
      ok = ok && item.has_value();
      if (item) read.push_back(*item);
    }
    if (ok) value = std::move(read);
    return ok;
  }

  const Node& mapping_;
  std::string prefix_;
  ReadContext& context_;
  std::vector<bool> used_;
  std::vector<std::string_view> known_;
};

// ---------------------------------------------------------------------------------------------
// Parsing and overrides

// The single YAML document of `text`, or an InputError with yaml-cpp's position.
Node ParseDocument(const std::string& text, const TextSource& src, const Origin& fallback,
                   Diagnostics& diagnostics, const std::string& key_path) {
  try {
    const std::vector<YAML::Node> documents = YAML::LoadAll(text);
    if (documents.size() > 1) {
      diagnostics.Add(src.At(documents[1].Mark(), fallback), key_path,
                      "expected a single YAML document, found " + std::to_string(documents.size()));
    }
    if (!documents.empty()) return Convert(documents[0], src, fallback);
    Node empty;
    empty.origin = fallback;
    return empty;
  } catch (const YAML::Exception& e) {
    diagnostics.Add(src.At(e.mark, fallback), key_path, e.msg);
    return Node{};
  }
}

void InsertOverride(const std::vector<std::pair<std::string, Origin>>& keys, Node value,
                    Node& root);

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
  std::vector<std::pair<std::string, Origin>> keys;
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

// Puts `value` at the dotted key `keys` (each with where it was written) into the tree, creating
// mappings on the way and replacing a non-mapping that stands in the way.
void InsertOverride(const std::vector<std::pair<std::string, Origin>>& keys, Node value,
                    Node& root) {
  Node* mapping = &root;
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    Entry* entry = FindEntry(*mapping, keys[i].first);
    if (entry == nullptr) {
      mapping->entries.push_back({keys[i].first, true, keys[i].second, {}});
      entry = &mapping->entries.back();
    }
    if (entry->value.kind != Node::Kind::kMapping) {
      entry->value = Node{};
      entry->value.kind = Node::Kind::kMapping;
      entry->value.origin = keys[i].second;
    }
    mapping = &entry->value;
  }
  if (Entry* entry = FindEntry(*mapping, keys.back().first)) {
    entry->value = std::move(value);
  } else {
    mapping->entries.push_back({keys.back().first, true, keys.back().second, std::move(value)});
  }
}

// ---------------------------------------------------------------------------------------------
// Writing: a visitor over Scenario::Visit

// Emits every field in `Visit` order: block mappings, numbers as round-trip floats, lists of
// numbers in flow style, constant profiles as a plain number.
class Writer {
 public:
  explicit Writer(YAML::Emitter& out) : out_(out) {}

  void String(const char* key, const std::string& value, const char*) {
    out_ << YAML::Key << key << YAML::Value << value;
  }
  void Seed(const char* key, std::int64_t value, const char*) {
    out_ << YAML::Key << key << YAML::Value << value;
  }
  void Integer(const char* key, int value, int, int, const char*) {
    out_ << YAML::Key << key << YAML::Value << value;
  }
  void Number(const char* key, double value, const Bounds&, const char*) {
    out_ << YAML::Key << key << YAML::Value << YamlFloat(value);
  }
  void Boolean(const char* key, bool value, const char*) {
    out_ << YAML::Key << key << YAML::Value << (value ? "true" : "false");
  }

  template <class E>
  void Choice(const char* key, const E& value,
              std::initializer_list<std::pair<const char*, E>> choices, const char*) {
    for (const auto& [name, choice] : choices) {
      if (choice == value) out_ << YAML::Key << key << YAML::Value << name;
    }
  }

  void Vector(const char* key, const std::vector<double>& value, const Bounds&, const char*) {
    out_ << YAML::Key << key << YAML::Value;
    Numbers(value);
  }

  void ProfileField(const char* key, const char* value_key, const Profile& profile, const Bounds&,
                    const char*) {
    out_ << YAML::Key << key << YAML::Value;
    if (profile.x.empty() && profile.values.size() == 1) {
      out_ << YamlFloat(profile.values[0]);
      return;
    }
    out_ << YAML::BeginMap << YAML::Key << "x" << YAML::Value;
    Numbers(profile.x);
    out_ << YAML::Key << value_key << YAML::Value;
    Numbers(profile.values);
    out_ << YAML::EndMap;
  }

  template <class T>
  void Section(const char* key, T& section) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
    section.Visit(*this);
    out_ << YAML::EndMap;
  }

 private:
  void Numbers(const std::vector<double>& values) {
    out_ << YAML::Flow << YAML::BeginSeq;
    for (double v : values) out_ << YamlFloat(v);
    out_ << YAML::EndSeq;
  }

  YAML::Emitter& out_;
};

// Reads the scenario of a document tree (file and overrides merged) and checks the cross-field
// rules; every problem goes to `diagnostics`.
Scenario ReadScenarioTree(const Node& root, Diagnostics& diagnostics) {
  ReadContext context{diagnostics, {}};
  Scenario scenario;
  Reader reader(root, "", context);
  scenario.Visit(reader);
  reader.Finish();

  for (ConfigIssue& issue : ValidateScenario(scenario)) {
    // A field reported already keeps its default, which may break a rule the file does not.
    if (diagnostics.Covers(issue.key_path)) continue;
    const auto given = context.given.find(issue.key_path);
    diagnostics.Add(given != context.given.end() ? given->second : Origin{},
                    std::move(issue.key_path), std::move(issue.message));
  }
  return scenario;
}

}  // namespace

Scenario LoadScenarioText(const std::string& text, const std::string& file_name,
                          const std::vector<Override>& overrides) {
  Diagnostics diagnostics(file_name);
  Node root = ParseDocument(text, TextSource{}, Origin{0, 1, 1}, diagnostics, "");
  if (!diagnostics.empty()) throw InputError(diagnostics.Sorted());  // no tree to check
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

Scenario LoadScenarioFile(const std::string& path, const std::vector<Override>& overrides) {
  return LoadScenarioText(common::ReadInputFile(path, "scenario file"), path, overrides);
}

std::string ScenarioToYaml(const Scenario& scenario) {
  Scenario copy = scenario;  // Visit is non-const: the same list serves reading and writing
  YAML::Emitter out;
  Writer writer(out);
  out << YAML::BeginMap;
  copy.Visit(writer);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

// ---------------------------------------------------------------------------------------------
// Tolerance file of `curesim compare`: a mapping from absolute paths to {rtol, atol}

ToleranceTable LoadToleranceText(const std::string& text, const std::string& file_name) {
  Diagnostics diagnostics(file_name);
  const Node root = ParseDocument(text, TextSource{}, Origin{0, 1, 1}, diagnostics, "");
  if (!diagnostics.empty()) throw InputError(diagnostics.Sorted());
  ToleranceTable table;
  if (root.kind == Node::Kind::kNull) return table;  // an empty file (or only comments)
  if (root.kind != Node::Kind::kMapping) {
    diagnostics.Add(root.origin, "",
                    "expected a mapping of paths to {rtol, atol}, got " + Describe(root));
    throw InputError(diagnostics.Sorted());
  }

  ReadContext context{diagnostics, {}};
  const auto& entries = root.entries;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Entry& entry = entries[i];
    if (!entry.key_is_scalar) {
      diagnostics.Add(entry.key_origin, "", "keys must be plain strings");
      continue;
    }
    const Entry* first = nullptr;
    for (std::size_t j = 0; j < i && first == nullptr; ++j) {
      if (entries[j].key_is_scalar && entries[j].key == entry.key) first = &entries[j];
    }
    if (first != nullptr) {
      diagnostics.Add(entry.key_origin, entry.key,
                      "duplicate path; first given at line " +
                          std::to_string(first->key_origin.line) + ", column " +
                          std::to_string(first->key_origin.column));
      continue;
    }
    if (!entry.key.starts_with('/')) {
      diagnostics.Add(entry.key_origin, entry.key,
                      "expected an absolute path: a dataset or group (/plant/cure, /plant), an "
                      "attribute (/metrics@energy) or / for everything");
      continue;
    }
    if (entry.value.kind != Node::Kind::kMapping) {
      diagnostics.Add(entry.value.origin, entry.key,
                      "expected a mapping {rtol: R, atol: A}, got " + Describe(entry.value));
      continue;
    }
    // NaN marks "not given": Reader assigns only valid values, and valid values are finite.
    double rtol = std::numeric_limits<double>::quiet_NaN();
    double atol = std::numeric_limits<double>::quiet_NaN();
    Reader reader(entry.value, entry.key, context);
    reader.Number("rtol", rtol, NonNegative(), "relative tolerance");
    reader.Number("atol", atol, NonNegative(), "absolute tolerance");
    reader.Finish();
    ToleranceOverride& t = table[entry.key];
    if (!std::isnan(rtol)) t.rtol = rtol;
    if (!std::isnan(atol)) t.atol = atol;
    if (entry.value.entries.empty()) {
      diagnostics.Add(entry.value.origin, entry.key, "give rtol, atol or both");
    }
  }
  if (!diagnostics.empty()) throw InputError(diagnostics.Sorted());
  return table;
}

ToleranceTable LoadToleranceFile(const std::string& path) {
  return LoadToleranceText(common::ReadInputFile(path, "tolerance file"), path);
}

// ---------------------------------------------------------------------------------------------
// Sweep files (sweep_file.hpp). The sweep file is parsed into the same document tree; each run's
// overrides are nodes of that tree inserted into a copy of the base scenario's tree, so that a bad
// value is reported where the sweep file writes it, and read by the same Reader as a scenario.

namespace {

// The source index of the sweep file in the sweep's diagnostics; 0 is the base scenario.
constexpr int kSweepSource = 1;

// A plain scalar that reads back the same in any `--set` value: numbers, booleans, plain words.
bool IsSafePlain(const std::string& text) {
  if (text.empty() || text == "-") return false;
  return std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '.' || c == '+' ||
           c == '-';
  });
}

std::string DoubleQuoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          static constexpr char kHex[] = "0123456789abcdef";
          out += "\\x";
          out += kHex[(c >> 4) & 0xf];
          out += kHex[c & 0xf];
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

// YAML flow text that parses back to the same node: the VALUE of `--set KEY=VALUE`. Scalars that
// were quoted, or would not read back alone, are double-quoted (they are strings either way).
std::string FlowText(const Node& node) {
  switch (node.kind) {
    case Node::Kind::kNull:
      return "null";
    case Node::Kind::kScalar:
      return node.plain && IsSafePlain(node.text) ? node.text : DoubleQuoted(node.text);
    case Node::Kind::kSequence: {
      std::string out = "[";
      for (std::size_t i = 0; i < node.items.size(); ++i) {
        if (i > 0) out += ", ";
        out += FlowText(node.items[i]);
      }
      return out + "]";
    }
    case Node::Kind::kMapping: {
      std::string out = "{";
      for (std::size_t i = 0; i < node.entries.size(); ++i) {
        const std::string& key = node.entries[i].key;
        if (i > 0) out += ", ";
        out +=
            (IsSafePlain(key) ? key : DoubleQuoted(key)) + ": " + FlowText(node.entries[i].value);
      }
      return out + "}";
    }
  }
  return "null";
}

std::string Position(const Origin& at) {
  return "line " + std::to_string(at.line) + ", column " + std::to_string(at.column);
}

// The entries of a mapping of the sweep file, first occurrences only; reports keys that are not
// scalars and duplicate keys.
std::vector<const Entry*> UniqueEntries(const Node& mapping, const std::string& prefix,
                                        Diagnostics& diagnostics) {
  std::vector<const Entry*> out;
  const auto& entries = mapping.entries;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const Entry& entry = entries[i];
    if (!entry.key_is_scalar) {
      diagnostics.Add(entry.key_origin, prefix, "keys must be plain strings");
      continue;
    }
    const auto first =
        std::find_if(out.begin(), out.end(), [&](const Entry* e) { return e->key == entry.key; });
    if (first != out.end()) {
      diagnostics.Add(entry.key_origin, JoinPath(prefix, entry.key),
                      "duplicate key; first given at " + Position((*first)->key_origin));
      continue;
    }
    out.push_back(&entry);
  }
  return out;
}

// One override key of `set`, a case or the grid, split at its dots with the column of each part.
struct OverrideKey {
  std::string key;
  Origin origin;
  std::vector<std::pair<std::string, Origin>> parts;
};

std::optional<OverrideKey> ReadOverrideKey(const Entry& entry, const std::string& where,
                                           Diagnostics& diagnostics) {
  const std::string& key = entry.key;
  const std::string path = where + " " + key;
  const auto fail = [&](const std::string& message) {
    diagnostics.Add(entry.key_origin, where, "'" + key + "': " + message);
    return std::nullopt;
  };
  if (key.empty()) return fail("empty key; expected a dotted scenario key, e.g. setpoint.cure");
  if (key.find_first_of("= \t") != std::string::npos) {
    return fail("a dotted scenario key cannot contain '=' or blanks");
  }
  if (key == "seed") return fail("the seed of each run is given by 'seeds' (a top-level key)");
  if (key == "output" || key.starts_with("output.")) {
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

struct FixedOverride {
  OverrideKey key;
  const Node* value;
  std::string text;  // FlowText(*value)
};

struct GridAxis {
  OverrideKey key;
  std::vector<const Node*> values;
  std::vector<std::string> texts;
};

struct SeedValue {
  std::int64_t seed;
  Origin origin;
};

// Where a key was first given, for the rule that a key appears in one of set, cases, grid.
using KeyPlaces = std::map<std::string, std::pair<std::string, Origin>>;

void CheckSinglePlace(const OverrideKey& key, const std::string& where, KeyPlaces& places,
                      bool record, Diagnostics& diagnostics) {
  const auto found = places.find(key.key);
  if (found != places.end() && found->second.first != where) {
    diagnostics.Add(key.origin, where,
                    "'" + key.key + "' is also given in " + found->second.first + " at " +
                        Position(found->second.second) +
                        "; a key may be set in only one of set, cases and grid");
    return;
  }
  if (record && found == places.end()) places[key.key] = {where, key.origin};
}

// A mapping of overrides (`set`, one case): key -> any value.
std::vector<FixedOverride> ReadOverrideSet(const Node& node, const std::string& where,
                                           Diagnostics& diagnostics) {
  std::vector<FixedOverride> out;
  if (node.kind == Node::Kind::kNull) return out;
  if (node.kind != Node::Kind::kMapping) {
    diagnostics.Add(node.origin, where,
                    "expected a mapping of dotted keys to values, e.g. {setpoint.cure: 0.7}, got " +
                        Describe(node));
    return out;
  }
  for (const Entry* entry : UniqueEntries(node, where, diagnostics)) {
    if (auto key = ReadOverrideKey(*entry, where, diagnostics)) {
      out.push_back({std::move(*key), &entry->value, FlowText(entry->value)});
    }
  }
  return out;
}

std::vector<GridAxis> ReadGrid(const Node& node, Diagnostics& diagnostics) {
  std::vector<GridAxis> out;
  if (node.kind == Node::Kind::kNull) return out;
  if (node.kind != Node::Kind::kMapping) {
    diagnostics.Add(node.origin, "grid",
                    "expected a mapping of dotted keys to lists of values, e.g. "
                    "{setpoint.cure: [0.5, 0.6]}, got " +
                        Describe(node));
    return out;
  }
  for (const Entry* entry : UniqueEntries(node, "grid", diagnostics)) {
    auto key = ReadOverrideKey(*entry, "grid", diagnostics);
    if (!key) continue;
    const Node& values = entry->value;
    if (values.kind != Node::Kind::kSequence) {
      diagnostics.Add(values.origin, "grid",
                      "'" + key->key + "': expected a list of values, got " + Describe(values) +
                          " (a single value belongs in 'set')");
      continue;
    }
    if (values.items.empty()) {
      diagnostics.Add(values.origin, "grid", "'" + key->key + "': the list of values is empty");
      continue;
    }
    GridAxis axis{std::move(*key), {}, {}};
    for (const Node& value : values.items) {
      axis.values.push_back(&value);
      axis.texts.push_back(FlowText(value));
    }
    out.push_back(std::move(axis));
  }
  return out;
}

std::optional<std::int64_t> ReadSeedInteger(const Node& node, const std::string& key_path,
                                            std::int64_t min, std::int64_t max,
                                            Diagnostics& diagnostics) {
  std::int64_t value = 0;
  const Parsed parsed = node.kind == Node::Kind::kScalar && node.plain
                            ? ParseInteger(node.text, value)
                            : Parsed::kNotANumber;
  if (parsed != Parsed::kOk) {
    diagnostics.Add(node.origin, key_path,
                    parsed == Parsed::kOutOfRange
                        ? "= " + node.text + " does not fit in a 64-bit integer"
                        : "expected an integer, got " + Describe(node));
    return std::nullopt;
  }
  if (value < min || value > max) {
    diagnostics.Add(node.origin, key_path,
                    "= " + node.text + " must be " +
                        (max == std::numeric_limits<std::int64_t>::max()
                             ? ">= " + std::to_string(min)
                             : "in [" + std::to_string(min) + ", " + std::to_string(max) + "]"));
    return std::nullopt;
  }
  return value;
}

// `seeds: [1, 2, 3]` or `seeds: {first: 1, count: 8}`.
std::vector<SeedValue> ReadSeeds(const Node& node, Diagnostics& diagnostics) {
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  std::vector<SeedValue> out;
  if (node.kind == Node::Kind::kNull) return out;
  if (node.kind == Node::Kind::kSequence) {
    if (node.items.empty()) diagnostics.Add(node.origin, "seeds", "the list of seeds is empty");
    for (std::size_t i = 0; i < node.items.size(); ++i) {
      const Node& item = node.items[i];
      const auto seed =
          ReadSeedInteger(item, "seeds[" + std::to_string(i) + "]", 0, kMax, diagnostics);
      if (!seed) continue;
      const auto first =
          std::find_if(out.begin(), out.end(), [&](const SeedValue& s) { return s.seed == *seed; });
      if (first != out.end()) {
        diagnostics.Add(
            item.origin, "seeds[" + std::to_string(i) + "]",
            "= " + item.text + " is a duplicate; first given at " + Position(first->origin));
        continue;
      }
      out.push_back({*seed, item.origin});
    }
    return out;
  }
  if (node.kind != Node::Kind::kMapping) {
    diagnostics.Add(
        node.origin, "seeds",
        "expected a list of seeds [1, 2, 3] or {first: 1, count: 8}, got " + Describe(node));
    return out;
  }
  std::optional<std::int64_t> first = 1;
  std::optional<std::int64_t> count;
  bool count_given = false;
  for (const Entry* entry : UniqueEntries(node, "seeds", diagnostics)) {
    if (entry->key == "first") {
      first = ReadSeedInteger(entry->value, "seeds.first", 0, kMax, diagnostics);
    } else if (entry->key == "count") {
      count_given = true;
      count = ReadSeedInteger(entry->value, "seeds.count", 1,
                              static_cast<std::int64_t>(kMaxSweepRuns), diagnostics);
    } else {
      diagnostics.Add(entry->key_origin, JoinPath("seeds", entry->key),
                      UnknownKeyMessage(entry->key, {"first", "count"}));
    }
  }
  if (!count_given) {
    diagnostics.Add(node.origin, "seeds", "missing key 'count' (the number of seeds)");
  }
  if (!first || !count) return out;
  if (*first > kMax - (*count - 1)) {
    diagnostics.Add(node.origin, "seeds", "first + count - 1 does not fit in a 64-bit integer");
    return out;
  }
  for (std::int64_t i = 0; i < *count; ++i) out.push_back({*first + i, node.origin});
  return out;
}

std::string ReadScalarText(const Node& node, const std::string& key_path,
                           Diagnostics& diagnostics) {
  if (node.kind != Node::Kind::kScalar) {
    diagnostics.Add(node.origin, key_path, "expected a string, got " + Describe(node));
    return {};
  }
  return node.text;
}

// `dir/../x.yaml` as `x.yaml` where that names the same file (not past a symbolic link).
std::string BaseScenarioPath(const std::string& sweep_path, const std::string& scenario) {
  const std::filesystem::path joined =
      std::filesystem::path(sweep_path).parent_path() / std::filesystem::path(scenario);
  const std::filesystem::path normal = joined.lexically_normal();
  std::error_code error;
  if (normal != joined && !std::filesystem::equivalent(normal, joined, error)) {
    return joined.string();
  }
  return normal.empty() ? joined.string() : normal.string();
}

}  // namespace

Sweep LoadSweepFile(const std::string& path) {
  const std::string text = common::ReadInputFile(path, "sweep file");
  Diagnostics diagnostics(path);
  diagnostics.AddSource(path);  // kSweepSource
  const TextSource source{kSweepSource, false, 0};
  const Node root = ParseDocument(text, source, Origin{kSweepSource, 1, 1}, diagnostics, "");
  if (!diagnostics.empty()) throw InputError(diagnostics.Sorted());
  if (root.kind != Node::Kind::kMapping) {
    diagnostics.Add(root.origin, "",
                    "expected a mapping with 'scenario' and any of 'name', 'set', 'cases', "
                    "'grid', 'seeds', got " +
                        Describe(root));
    throw InputError(diagnostics.Sorted());
  }

  Sweep sweep;
  sweep.file = path;
  sweep.name = std::filesystem::path(path).stem().string();
  std::optional<std::string> scenario;
  Origin scenario_origin;
  std::vector<FixedOverride> set;
  std::vector<std::vector<FixedOverride>> cases;
  std::vector<GridAxis> grid;
  std::vector<SeedValue> seeds;
  const std::vector<std::string_view> known = {"name", "scenario", "set", "cases", "grid", "seeds"};
  for (const Entry* entry : UniqueEntries(root, "", diagnostics)) {
    const Node& value = entry->value;
    if (entry->key == "name") {
      const Origin at = value.origin;
      sweep.name = ReadScalarText(value, "name", diagnostics);
      if (sweep.name.empty() || sweep.name == "." || sweep.name == ".." ||
          sweep.name.find('/') != std::string::npos) {
        diagnostics.Add(at, "name",
                        "= '" + sweep.name +
                            "' must be a non-empty file name without '/' (it names the output "
                            "directory results/<name>/)");
      }
    } else if (entry->key == "scenario") {
      scenario = ReadScalarText(value, "scenario", diagnostics);
      scenario_origin = value.origin;
      if (scenario->empty() && value.kind == Node::Kind::kScalar) {
        diagnostics.Add(value.origin, "scenario", "is empty; expected the base scenario file");
      }
    } else if (entry->key == "set") {
      set = ReadOverrideSet(value, "set", diagnostics);
    } else if (entry->key == "cases") {
      if (value.kind == Node::Kind::kNull) continue;
      if (value.kind != Node::Kind::kSequence) {
        diagnostics.Add(value.origin, "cases",
                        "expected a list of override sets, e.g. [{setpoint.cure: 0.7}], got " +
                            Describe(value));
        continue;
      }
      if (value.items.empty()) diagnostics.Add(value.origin, "cases", "the list of cases is empty");
      for (std::size_t i = 0; i < value.items.size(); ++i) {
        cases.push_back(
            ReadOverrideSet(value.items[i], "cases[" + std::to_string(i) + "]", diagnostics));
      }
    } else if (entry->key == "grid") {
      grid = ReadGrid(value, diagnostics);
    } else if (entry->key == "seeds") {
      seeds = ReadSeeds(value, diagnostics);
    } else {
      diagnostics.Add(entry->key_origin, entry->key, UnknownKeyMessage(entry->key, known));
    }
  }
  if (!scenario) {
    diagnostics.Add(root.origin, "scenario",
                    "missing key 'scenario' (the base scenario file, relative to the sweep file)");
  }

  // A key is set in one place only: `set`, the cases (any number of them), or the grid.
  KeyPlaces places;
  for (const FixedOverride& o : set) CheckSinglePlace(o.key, "set", places, true, diagnostics);
  for (const GridAxis& axis : grid) CheckSinglePlace(axis.key, "grid", places, true, diagnostics);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    for (const FixedOverride& o : cases[i]) {
      CheckSinglePlace(o.key, "cases", places, false, diagnostics);
    }
  }

  // The number of runs, before anything is expanded.
  std::size_t run_count = 1;
  std::vector<std::size_t> factors = {std::max<std::size_t>(1, cases.size()),
                                      std::max<std::size_t>(1, seeds.size())};
  for (const GridAxis& axis : grid) factors.push_back(axis.values.size());
  for (const std::size_t f : factors) {
    if (run_count > kMaxSweepRuns / f) {
      diagnostics.Add(root.origin, "",
                      "the sweep has more than " + std::to_string(kMaxSweepRuns) + " runs");
      break;
    }
    run_count *= f;
  }
  if (!diagnostics.empty()) throw InputError(diagnostics.Sorted());

  // The base scenario, parsed once.
  sweep.scenario_path = BaseScenarioPath(path, *scenario);
  std::string base_text;
  try {
    base_text = common::ReadInputFile(sweep.scenario_path, "scenario file");
  } catch (const InputError& e) {
    diagnostics.Add(
        scenario_origin, "scenario",
        "= " + *scenario + ": " + sweep.scenario_path + ": " + e.diagnostics().front().message);
    throw InputError(diagnostics.Sorted());
  }
  Node base;
  {
    Diagnostics base_diagnostics(sweep.scenario_path);
    base = ParseDocument(base_text, TextSource{}, Origin{0, 1, 1}, base_diagnostics, "");
    if (base.kind != Node::Kind::kMapping && base.kind != Node::Kind::kNull &&
        base_diagnostics.empty()) {
      base_diagnostics.Add(base.origin, "", "expected a mapping of keys, got " + Describe(base));
    }
    if (!base_diagnostics.empty()) throw InputError(base_diagnostics.Sorted());
    if (base.kind == Node::Kind::kNull) {
      base = Node{};
      base.kind = Node::Kind::kMapping;
    }
  }

  // Summary columns: set's keys, the cases' keys in first appearance, the grid's keys.
  const auto add_column = [&](const std::string& key) {
    if (std::find(sweep.override_keys.begin(), sweep.override_keys.end(), key) ==
        sweep.override_keys.end()) {
      sweep.override_keys.push_back(key);
    }
  };
  for (const FixedOverride& o : set) add_column(o.key.key);
  for (const auto& one_case : cases) {
    for (const FixedOverride& o : one_case) add_column(o.key.key);
  }
  for (const GridAxis& axis : grid) add_column(axis.key.key);
  sweep.seeds_per_point = std::max<std::size_t>(1, seeds.size());

  // Expand and validate every run; each distinct problem is reported once.
  std::vector<Diagnostic> problems;
  std::vector<std::string> seen;
  const std::size_t case_count = std::max<std::size_t>(1, cases.size());
  const std::size_t grid_count = run_count / case_count / sweep.seeds_per_point;
  sweep.runs.reserve(run_count);
  std::vector<std::size_t> at(grid.size());
  for (std::size_t c = 0; c < case_count; ++c) {
    for (std::size_t g = 0; g < grid_count; ++g) {
      for (std::size_t a = grid.size(), rest = g; a-- > 0;) {  // the last axis varies fastest
        at[a] = rest % grid[a].values.size();
        rest /= grid[a].values.size();
      }
      for (std::size_t s = 0; s < sweep.seeds_per_point; ++s) {
        Node tree = base;
        SweepRun run;
        const auto apply = [&](const OverrideKey& key, const Node& value, const std::string& text) {
          InsertOverride(key.parts, value, tree);
          run.overrides.push_back({key.key, text});
        };
        for (const FixedOverride& o : set) apply(o.key, *o.value, o.text);
        if (!cases.empty()) {
          for (const FixedOverride& o : cases[c]) apply(o.key, *o.value, o.text);
        }
        for (std::size_t a = 0; a < grid.size(); ++a) {
          apply(grid[a].key, *grid[a].values[at[a]], grid[a].texts[at[a]]);
        }
        if (!seeds.empty()) {
          Node seed;
          seed.kind = Node::Kind::kScalar;
          seed.plain = true;
          seed.text = std::to_string(seeds[s].seed);
          seed.origin = seeds[s].origin;
          InsertOverride({{"seed", seeds[s].origin}}, std::move(seed), tree);
        }
        Diagnostics run_diagnostics(sweep.scenario_path);
        run_diagnostics.AddSource(path);  // kSweepSource
        run.scenario = ReadScenarioTree(tree, run_diagnostics);
        run.seed = run.scenario.seed;
        for (Diagnostic& d : run_diagnostics.Sorted()) {
          std::string text = d.Format();
          if (std::find(seen.begin(), seen.end(), text) != seen.end()) continue;
          seen.push_back(std::move(text));
          problems.push_back(std::move(d));
        }
        sweep.runs.push_back(std::move(run));
      }
    }
  }
  if (!problems.empty()) {
    // The base scenario's problems first, then the sweep file's, each in reading order.
    std::stable_sort(
        problems.begin(), problems.end(), [&](const Diagnostic& a, const Diagnostic& b) {
          const auto key = [&](const Diagnostic& d) {
            return std::tuple(d.line == 0, d.file != sweep.scenario_path, d.line, d.column);
          };
          return key(a) < key(b);
        });
    throw InputError(std::move(problems));
  }
  return sweep;
}

}  // namespace curesim::config
