// Strict reading of typed values from the document tree (reader.hpp): numbers as YAML 1.2
// core-schema floats and decimal integers checked against their bounds, the `Reader` visitor over
// `Visit`, and the scenario of a whole tree.
#include "reader.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <limits>

#include "absorption_image.hpp"
#include "curesim/common/text.hpp"

namespace curesim::config {

namespace {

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

}  // namespace

// ---------------------------------------------------------------------------------------------
// Single values

std::optional<double> ParseNumberText(std::string_view text, const Bounds& bounds,
                                      std::string& problem) {
  double value = 0.0;
  switch (ParseFloat(text, value)) {
    case Parsed::kNotANumber:
      problem = "expected a number, got '" + std::string(text) + "'";
      return std::nullopt;
    case Parsed::kNotFinite:
      problem = "= " + std::string(text) + " must be a finite number";
      return std::nullopt;
    case Parsed::kOutOfRange:
      problem = "= " + std::string(text) + " is outside the range of a double";
      return std::nullopt;
    case Parsed::kOk:
      break;
  }
  if (!Within(value, bounds)) {
    problem = "= " + std::string(text) + " must be " + DescribeBounds(bounds);
    return std::nullopt;
  }
  return value;
}

std::optional<double> ReadNumber(const Node& node, const std::string& key_path,
                                 const Bounds& bounds, Diagnostics& diagnostics) {
  double value = 0.0;
  const Parsed parsed = node.kind == Node::Kind::kScalar && node.plain
                            ? ParseFloat(node.text, value)
                            : Parsed::kNotANumber;
  switch (parsed) {
    case Parsed::kNotANumber:
      diagnostics.Add(node.origin, key_path, "expected a number, got " + Describe(node));
      return std::nullopt;
    case Parsed::kNotFinite:
      diagnostics.Add(node.origin, key_path, "= " + node.text + " must be a finite number");
      return std::nullopt;
    case Parsed::kOutOfRange:
      diagnostics.Add(node.origin, key_path,
                      "= " + node.text + " is outside the range of a double");
      return std::nullopt;
    case Parsed::kOk:
      break;
  }
  if (!Within(value, bounds)) {
    diagnostics.Add(node.origin, key_path, "= " + node.text + " must be " + DescribeBounds(bounds));
    return std::nullopt;
  }
  return value;
}

std::optional<std::int64_t> ReadInteger(const Node& node, const std::string& key_path,
                                        std::int64_t min, std::int64_t max,
                                        Diagnostics& diagnostics) {
  std::int64_t value = 0;
  const Parsed parsed = node.kind == Node::Kind::kScalar && node.plain
                            ? ParseInteger(node.text, value)
                            : Parsed::kNotANumber;
  if (parsed == Parsed::kNotANumber) {
    diagnostics.Add(node.origin, key_path, "expected an integer, got " + Describe(node));
    return std::nullopt;
  }
  if (parsed == Parsed::kOutOfRange) {
    diagnostics.Add(node.origin, key_path, "= " + node.text + " does not fit in a 64-bit integer");
    return std::nullopt;
  }
  if (value < min || value > max) {
    const std::string range = max == std::numeric_limits<std::int64_t>::max()
                                  ? ">= " + std::to_string(min)
                                  : "in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
    diagnostics.Add(node.origin, key_path, "= " + node.text + " must be " + range);
    return std::nullopt;
  }
  return value;
}

std::optional<std::string> ReadString(const Node& node, const std::string& key_path,
                                      Diagnostics& diagnostics) {
  if (node.kind != Node::Kind::kScalar) {
    diagnostics.Add(node.origin, key_path, "expected a string, got " + Describe(node));
    return std::nullopt;
  }
  return node.text;
}

// ---------------------------------------------------------------------------------------------
// Reader

Reader::Reader(const Node& mapping, std::string prefix, ReadContext& context)
    : prefix_(std::move(prefix)),
      context_(context),
      entries_(UniqueEntries(mapping, prefix_, context.diagnostics)),
      used_(entries_.size(), false) {}

void Reader::String(const char* key, std::string& value, const char* /*description*/) {
  const Node* node = Take(key);
  if (node == nullptr) return;
  if (auto read = ReadString(*node, Path(key), context_.diagnostics)) value = std::move(*read);
}

void Reader::Seed(const char* key, std::int64_t& value, const char* /*description*/) {
  const Node* node = Take(key);
  if (node == nullptr) return;
  if (const auto read = ReadInteger(*node, Path(key), 0, std::numeric_limits<std::int64_t>::max(),
                                    context_.diagnostics)) {
    value = *read;
  }
}

void Reader::Integer(const char* key, int& value, int min, int max, const char* /*description*/) {
  const Node* node = Take(key);
  if (node == nullptr) return;
  if (const auto read = ReadInteger(*node, Path(key), min, max, context_.diagnostics)) {
    value = static_cast<int>(*read);
  }
}

void Reader::Number(const char* key, double& value, const Bounds& bounds,
                    const char* /*description*/) {
  const Node* node = Take(key);
  if (node == nullptr) return;
  if (const auto read = ReadNumber(*node, Path(key), bounds, context_.diagnostics)) value = *read;
}

void Reader::Boolean(const char* key, bool& value, const char* /*description*/) {
  const Node* node = Take(key);
  if (node == nullptr) return;
  const bool scalar = node->kind == Node::Kind::kScalar && node->plain;
  if (scalar && (node->text == "true" || node->text == "True" || node->text == "TRUE")) {
    value = true;
  } else if (scalar && (node->text == "false" || node->text == "False" || node->text == "FALSE")) {
    value = false;
  } else {
    Report(node->origin, Path(key), "expected true or false, got " + Describe(*node));
  }
}

void Reader::Vector(const char* key, std::vector<double>& value, const Bounds& bounds,
                    const char* /*description*/) {
  ReadVector(key, value, bounds);
}

void Reader::ProfileField(const char* key, const char* value_key, Profile& profile,
                          const Bounds& bounds, const char* /*description*/,
                          const PanelExtent& extent) {
  const Node* node = Take(key);
  if (node == nullptr) return;
  const std::string path = Path(key);
  if (node->kind == Node::Kind::kScalar) {
    if (const auto read = ReadNumber(*node, path, bounds, context_.diagnostics)) {
      profile = {{}, {*read}, {}};
    }
    return;
  }
  if (node->kind != Node::Kind::kMapping) {
    Report(node->origin, path,
           "expected a number or a table {x: [...], " + std::string(value_key) + ": [...]}, got " +
               Describe(*node));
    return;
  }
  // Lengths and ordering are cross-field rules, checked by ValidateScenario.
  Reader table(*node, path, context_);
  if (table.Has("image")) {
    if (table.Has("x") || table.Has("y") || table.Has(value_key)) {
      Report(node->origin, path, "gives both an image and points; give one of them");
      return;
    }
    const Node& at = *table.Take("image");
    std::string dataset;
    table.String("dataset", dataset, "");
    table.Finish();
    const std::optional<std::string> image =
        ReadString(at, JoinPath(path, "image"), context_.diagnostics);
    if (!image) return;
    if (image->empty()) {
      Report(at.origin, JoinPath(path, "image"), "is empty; expected a CSV or HDF5 file");
      return;
    }
    const std::filesystem::path scenario_file = context_.diagnostics.file();
    if (std::optional<Profile> map =
            ReadAbsorptionImage({*image, dataset, scenario_file.parent_path().string(),
                                 extent.length_m, extent.width_m},
                                at.origin, JoinPath(path, "image"), bounds, context_.diagnostics)) {
      profile = std::move(*map);
    }
    return;
  }
  Profile read;
  const bool x_ok = table.ReadVector("x", read.x, Any());
  const bool map = table.Has("y");
  const bool y_ok = !map || table.ReadVector("y", read.y, Any());
  const bool values_ok = map ? table.ReadRows(value_key, read.values, bounds)
                             : table.ReadVector(value_key, read.values, bounds);
  table.Finish();
  for (const char* required : {"x", value_key}) {
    if (!table.Has(required)) {
      Report(node->origin, path,
             "missing key '" + std::string(required) + "'; " +
                 (map ? "a map needs 'x', 'y' and '" + std::string(value_key) + "'"
                      : "a table needs both 'x' and '" + std::string(value_key) + "'"));
    }
  }
  if (x_ok && y_ok && values_ok) profile = std::move(read);
}

void Reader::Finish() {
  for (std::size_t i = 0; i < used_.size(); ++i) {
    if (used_[i]) continue;
    const Entry& entry = *entries_[i];
    Report(entry.key_origin, Path(entry.key), UnknownKeyMessage(entry.key, known_));
  }
}

void Reader::Report(const Origin& at, std::string key_path, std::string message) {
  context_.diagnostics.Add(at, std::move(key_path), std::move(message));
}

bool Reader::Has(std::string_view key) const {
  return std::any_of(entries_.begin(), entries_.end(),
                     [&](const Entry* e) { return e->key == key; });
}

const Node* Reader::Take(std::string_view key) {
  known_.push_back(key);
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    if (entries_[i]->key == key) {
      used_[i] = true;
      context_.given[Path(key)] = entries_[i]->value.origin;
      return &entries_[i]->value;
    }
  }
  return nullptr;
}

bool Reader::ReadVector(const char* key, std::vector<double>& value, const Bounds& bounds) {
  const Node* node = Take(key);
  if (node == nullptr) return false;
  const std::string path = Path(key);
  if (node->kind != Node::Kind::kSequence) {
    Report(node->origin, path, "expected a sequence of numbers, got " + Describe(*node));
    return false;
  }
  std::vector<double> read;
  const bool ok = AppendNumbers(*node, path, bounds, read);
  if (ok) value = std::move(read);
  return ok;
}

bool Reader::ReadRows(const char* key, std::vector<double>& value, const Bounds& bounds) {
  const Node* node = Take(key);
  if (node == nullptr) return false;
  const std::string path = Path(key);
  if (node->kind != Node::Kind::kSequence) {
    Report(node->origin, path,
           "expected a sequence of rows (sequences of numbers), got " + Describe(*node));
    return false;
  }
  std::vector<double> read;
  bool ok = true;
  std::size_t columns = 0;
  for (std::size_t i = 0; i < node->items.size(); ++i) {
    const Node& row = node->items[i];
    const std::string row_path = path + "[" + std::to_string(i) + "]";
    context_.given[row_path] = row.origin;
    if (row.kind != Node::Kind::kSequence) {
      Report(row.origin, row_path, "expected a row (a sequence of numbers), got " + Describe(row));
      ok = false;
      continue;
    }
    if (i == 0) columns = row.items.size();
    if (row.items.size() != columns) {
      Report(row.origin, row_path,
             "has " + std::to_string(row.items.size()) + " entries but row 0 has " +
                 std::to_string(columns));
      ok = false;
    }
    ok = AppendNumbers(row, row_path, bounds, read) && ok;
  }
  if (ok) value = std::move(read);
  return ok;
}

bool Reader::AppendNumbers(const Node& sequence, const std::string& path, const Bounds& bounds,
                           std::vector<double>& out) {
  bool ok = true;
  for (std::size_t i = 0; i < sequence.items.size(); ++i) {
    const std::string item_path = path + "[" + std::to_string(i) + "]";
    context_.given[item_path] = sequence.items[i].origin;
    const auto item = ReadNumber(sequence.items[i], item_path, bounds, context_.diagnostics);
    ok = ok && item.has_value();
    if (item) out.push_back(*item);
  }
  return ok;
}

// ---------------------------------------------------------------------------------------------
// The scenario of a tree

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

}  // namespace curesim::config
