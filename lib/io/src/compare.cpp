// `curesim compare` (compare.hpp): the comparison of two files' items once they are in memory
// (read_run_file_items.cpp); no HDF5 here. The reports are written by compare_text.cpp and
// compare_json.cpp.

#include "curesim/io/compare.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "run_file_items.hpp"

namespace curesim::io {

std::string_view ToString(ItemStatus status) {
  switch (status) {
    case ItemStatus::kWithinTolerance:
      return "ok";
    case ItemStatus::kDiffers:
      return "differs";
    case ItemStatus::kMissingInResult:
      return "missing_in_result";
    case ItemStatus::kMissingInGolden:
      return "missing_in_golden";
    case ItemStatus::kShapeMismatch:
      return "shape_mismatch";
    case ItemStatus::kTypeMismatch:
      return "dtype_mismatch";
    case ItemStatus::kIgnored:
      return "ignored";
  }
  return "?";
}

bool CompareReport::Differs() const { return DifferingCount() > 0; }

std::size_t CompareReport::DifferingCount() const {
  return static_cast<std::size_t>(
      std::count_if(items.begin(), items.end(), [](const auto& item) { return !item.Passed(); }));
}

namespace {

using internal::FileItems;
using internal::ItemKey;
using internal::ItemPath;
using internal::StoredItem;
using internal::ValueKind;

bool IgnoredByDefault(const ItemKey& key) {
  if (key.first == "/") {
    for (const char* name : {"created", "host", "git_commit", "command_line", "software_version"}) {
      if (key.second == name) return true;
    }
  }
  if (key.first == "/controller/solve_time" && key.second.empty()) return true;
  if (key.first == "/metrics" && key.second.starts_with("solve_time_")) return true;
  return false;
}

// The item's own path, then its object (for an attribute), then the parent groups up to "/".
std::vector<std::string> ToleranceCandidates(const ItemKey& key) {
  std::vector<std::string> candidates;
  if (!key.second.empty()) candidates.push_back(ItemPath(key));
  std::string object = key.first;
  while (true) {
    candidates.push_back(object);
    if (object == "/") break;
    const std::size_t slash = object.rfind('/');
    object = slash == 0 ? "/" : object.substr(0, slash);
  }
  return candidates;
}

config::Tolerance ResolveTolerance(const ItemKey& key, const CompareOptions& options,
                                   std::vector<std::string>& used) {
  std::optional<double> rtol, atol;
  for (const std::string& candidate : ToleranceCandidates(key)) {
    const auto entry = options.tolerances.find(candidate);
    if (entry == options.tolerances.end()) continue;
    used.push_back(candidate);
    if (!rtol) rtol = entry->second.rtol;
    if (!atol) atol = entry->second.atol;
  }
  return {rtol.value_or(options.defaults.rtol), atol.value_or(options.defaults.atol)};
}

struct Coordinates {
  const std::vector<double>* time = nullptr;
  const std::vector<double>* x = nullptr;
};

const std::vector<double>* NumbersOf(const FileItems& items, const std::string& path) {
  const auto it = items.find({path, ""});
  if (it == items.end() || it->second.kind != ValueKind::kNumeric || it->second.shape.size() != 1) {
    return nullptr;
  }
  return &it->second.numbers;
}

ValueLocation Locate(const StoredItem& golden, std::uint64_t flat, const Coordinates& coordinates) {
  ValueLocation location;
  const std::size_t rank = golden.shape.size();
  location.index.resize(rank);
  for (std::size_t d = rank; d-- > 0;) {
    location.index[d] = flat % golden.shape[d];
    flat /= golden.shape[d];
  }
  for (std::size_t d = 0; d < rank; ++d) {
    std::string scale = d < golden.scales.size() ? golden.scales[d] : "";
    if (scale.empty()) {
      // No scale attached (a file from another writer): guess by length when unambiguous.
      const std::size_t k = coordinates.time ? coordinates.time->size() : 0;
      const std::size_t n = coordinates.x ? coordinates.x->size() : 0;
      if (golden.shape[d] == k && k != n) scale = "/time";
      if (golden.shape[d] == n && k != n) scale = "/x";
    }
    const auto at = [&](const std::vector<double>* values) -> std::optional<double> {
      if (values == nullptr || location.index[d] >= values->size()) return std::nullopt;
      return (*values)[location.index[d]];
    };
    if (scale == "/time") location.time_s = at(coordinates.time);
    if (scale == "/x") location.x_m = at(coordinates.x);
  }
  return location;
}

void CompareNumbers(const StoredItem& golden, const StoredItem& result,
                    const Coordinates& coordinates, ItemComparison& out) {
  const config::Tolerance t = *out.tolerance;
  double max_abs = 0.0, max_rel = 0.0;
  std::optional<std::uint64_t> max_abs_at, max_rel_at;
  for (std::uint64_t i = 0; i < golden.numbers.size(); ++i) {
    const double g = golden.numbers[i];
    const double r = result.numbers[i];
    bool pass = false;
    if (std::isfinite(g) && std::isfinite(r)) {
      const double abs_error = std::abs(r - g);
      pass = abs_error <= t.atol + t.rtol * std::abs(g);
      if (abs_error > max_abs) {
        max_abs = abs_error;
        max_abs_at = i;
      }
      if (g != 0.0 && abs_error / std::abs(g) > max_rel) {
        max_rel = abs_error / std::abs(g);
        max_rel_at = i;
      }
    } else {
      pass = (std::isnan(g) && std::isnan(r)) || g == r;  // same infinity
      if (!pass) {
        ++out.nonfinite_failing;
        if (!out.first_nonfinite_failure) {
          out.first_nonfinite_failure = Locate(golden, i, coordinates);
          out.first_nonfinite_failure->golden = g;
          out.first_nonfinite_failure->result = r;
          out.first_nonfinite_failure->error = std::abs(r - g);
        }
      }
    }
    if (!pass) ++out.failing;
  }
  out.count = golden.numbers.size();
  const auto location = [&](std::uint64_t i, double error) {
    ValueLocation l = Locate(golden, i, coordinates);
    l.golden = golden.numbers[i];
    l.result = result.numbers[i];
    l.error = error;
    return l;
  };
  if (max_abs_at) out.max_abs_error = location(*max_abs_at, max_abs);
  if (max_rel_at) out.max_rel_error = location(*max_rel_at, max_rel);
}

std::string Quote(std::string_view text) {
  constexpr std::size_t kMax = 72;
  std::string out = "\"";
  for (std::size_t i = 0; i < text.size() && i < kMax; ++i) {
    const char c = text[i];
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\t') {
      out += "\\t";
    } else {
      out += c;
    }
  }
  return out + (text.size() > kMax ? "...\"" : "\"");
}

std::vector<std::string_view> Lines(std::string_view text) {
  std::vector<std::string_view> lines;
  while (true) {
    const std::size_t end = text.find('\n');
    lines.push_back(text.substr(0, end));
    if (end == std::string_view::npos) break;
    text.remove_prefix(end + 1);
  }
  return lines;
}

// `line 14: golden "...", result "..."`, prefixed by `element [i]: ` for arrays.
std::string FirstDifference(std::string_view golden, std::string_view result) {
  const auto g = Lines(golden);
  const auto r = Lines(result);
  std::size_t line = 0;
  while (line < g.size() && line < r.size() && g[line] == r[line]) ++line;
  const auto side = [](const std::vector<std::string_view>& lines, std::size_t i) {
    return i < lines.size() ? Quote(lines[i]) : std::string("(no such line)");
  };
  if (g.size() == 1 && r.size() == 1) return "golden " + side(g, 0) + ", result " + side(r, 0);
  return "line " + std::to_string(line + 1) + ": golden " + side(g, line) + ", result " +
         side(r, line);
}

void CompareStrings(const StoredItem& golden, const StoredItem& result, ItemComparison& out) {
  out.count = golden.strings.size();
  for (std::size_t i = 0; i < golden.strings.size(); ++i) {
    if (golden.strings[i] == result.strings[i]) continue;
    if (out.failing++ == 0) {
      out.first_difference = (golden.shape.empty() ? "" : "element " + std::to_string(i) + ": ") +
                             FirstDifference(golden.strings[i], result.strings[i]);
    }
  }
}

// Both sides present with the same type and shape: the values, unless they are ignored.
void CompareValues(const ItemKey& key, const StoredItem& golden, const StoredItem& result,
                   const CompareOptions& options, const Coordinates& coordinates,
                   std::vector<std::string>& used, ItemComparison& out) {
  if (IgnoredByDefault(key) || golden.kind == ValueKind::kOther) {
    out.status = ItemStatus::kIgnored;
    return;
  }
  if (golden.kind == ValueKind::kNumeric) {
    out.tolerance = ResolveTolerance(key, options, used);
    CompareNumbers(golden, result, coordinates, out);
  } else {
    CompareStrings(golden, result, out);
  }
  out.status = out.failing > 0 ? ItemStatus::kDiffers : ItemStatus::kWithinTolerance;
}

// Structure first (present on both sides, same type, same shape), then the values.
ItemComparison CompareItem(const ItemKey& key, const FileItems& golden, const FileItems& result,
                           const CompareOptions& options, const Coordinates& coordinates,
                           std::vector<std::string>& used) {
  ItemComparison out;
  out.path = ItemPath(key);
  out.is_attribute = !key.second.empty();
  const auto g = golden.find(key);
  const auto r = result.find(key);
  if (g != golden.end()) {
    out.golden_type = g->second.type_name;
    out.golden_shape = g->second.shape;
  }
  if (r != result.end()) {
    out.result_type = r->second.type_name;
    out.result_shape = r->second.shape;
  }
  if (r == result.end()) {
    out.status = ItemStatus::kMissingInResult;
  } else if (g == golden.end()) {
    out.status = ItemStatus::kMissingInGolden;
  } else if (g->second.type_name != r->second.type_name) {
    out.status = ItemStatus::kTypeMismatch;
  } else if (g->second.shape != r->second.shape) {
    out.status = ItemStatus::kShapeMismatch;
  } else {
    CompareValues(key, g->second, r->second, options, coordinates, used, out);
  }
  return out;
}

// The items of either file, sorted: each object followed by its attributes.
std::vector<ItemKey> UnionOfKeys(const FileItems& golden, const FileItems& result) {
  std::vector<ItemKey> keys;
  for (const auto& [key, item] : golden) keys.push_back(key);
  for (const auto& [key, item] : result) {
    if (!golden.contains(key)) keys.push_back(key);
  }
  std::sort(keys.begin(), keys.end());
  return keys;
}

}  // namespace

CompareReport CompareRunFiles(const std::string& golden_path, const std::string& result_path,
                              const CompareOptions& options) {
  const FileItems golden = internal::ReadRunFileItems(golden_path);
  const FileItems result = internal::ReadRunFileItems(result_path);

  CompareReport report;
  report.golden_path = golden_path;
  report.result_path = result_path;
  report.defaults = options.defaults;
  const Coordinates coordinates{NumbersOf(golden, "/time"), NumbersOf(golden, "/x")};
  std::vector<std::string> used;
  for (const ItemKey& key : UnionOfKeys(golden, result)) {
    report.items.push_back(CompareItem(key, golden, result, options, coordinates, used));
  }
  for (const auto& [path, tolerance] : options.tolerances) {
    if (std::find(used.begin(), used.end(), path) == used.end()) {
      report.unused_tolerances.push_back(path);
    }
  }
  return report;
}

}  // namespace curesim::io
