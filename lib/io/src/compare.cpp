// `curesim compare` (compare.hpp): the comparison of two files' items, read through
// RunFileReader (read_run_file_items.cpp): attributes from memory, datasets block by block, so
// that memory stays bounded whatever the files hold; no HDF5 here. The reports are written by
// compare_text.cpp and compare_json.cpp.

#include "curesim/io/compare.hpp"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "curesim/common/hdf5_support.hpp"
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

// Values per block: about 8 MB of doubles per side.
constexpr std::uint64_t kBlockValues = std::uint64_t{1} << 20;

using internal::Block;
using internal::ObjectKind;
using internal::RunFileReader;

// The golden file's /time, /x, (a panel's) /y and (subsampled histories') /frame_time, read one
// value at a time where a report needs one.
struct Coordinates {
  const RunFileReader& golden;
  std::uint64_t time_count = 0;  // 0 when the file has no 1-D numeric /time
  std::uint64_t x_count = 0;
  std::uint64_t y_count = 0;
  std::uint64_t frame_time_count = 0;

  std::optional<double> At(const std::string& scale, std::uint64_t index) const {
    const std::uint64_t count = scale == "/time"         ? time_count
                                : scale == "/x"          ? x_count
                                : scale == "/y"          ? y_count
                                : scale == "/frame_time" ? frame_time_count
                                                         : 0;
    if (index >= count) return std::nullopt;
    std::vector<double> value;
    golden.ReadBlock(scale, Block{index, 1, {index}, {1}}, value);
    return value.at(0);
  }
};

std::uint64_t LengthOf(const FileItems& items, const std::string& path) {
  const auto it = items.find({path, ""});
  if (it == items.end() || it->second.object != ObjectKind::kDataset ||
      it->second.kind != ValueKind::kNumeric || it->second.shape.size() != 1) {
    return 0;
  }
  return it->second.shape[0];
}

ValueLocation Locate(const StoredItem& golden, std::uint64_t flat, double g, double r, double error,
                     const Coordinates& coordinates) {
  ValueLocation location;
  location.golden = g;
  location.result = r;
  location.error = error;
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
      const std::uint64_t k = coordinates.time_count;
      const std::uint64_t n = coordinates.x_count;
      if (golden.shape[d] == k && k != n) scale = "/time";
      if (golden.shape[d] == n && k != n) scale = "/x";
    }
    if (scale == "/time" || scale == "/frame_time") {
      location.time_s = coordinates.At(scale, location.index[d]);
    }
    if (scale == "/x") location.x_m = coordinates.At(scale, location.index[d]);
    if (scale == "/y") location.y_m = coordinates.At(scale, location.index[d]);
  }
  return location;
}

// The values of an item, block by block: an attribute's from memory, a dataset's from its file.
struct Values {
  const RunFileReader& file;
  const std::string& path;
  const StoredItem& item;

  void Read(const Block& block, std::vector<double>& out) const {
    if (item.object == ObjectKind::kDataset) return file.ReadBlock(path, block, out);
    const auto first = item.numbers.begin() + static_cast<std::ptrdiff_t>(block.first);
    out.assign(first, first + static_cast<std::ptrdiff_t>(block.size));
  }
  void Read(const Block& block, std::vector<std::string>& out) const {
    if (item.object == ObjectKind::kDataset) return file.ReadBlock(path, block, out);
    const auto first = item.strings.begin() + static_cast<std::ptrdiff_t>(block.first);
    out.assign(first, first + static_cast<std::ptrdiff_t>(block.size));
  }
};

std::vector<Block> BlocksOf(const Values& golden) {
  if (golden.item.object == ObjectKind::kDataset) {
    return internal::SplitIntoBlocks(golden.item.shape, golden.item.chunk, kBlockValues);
  }
  const std::uint64_t count = golden.item.kind == ValueKind::kNumeric ? golden.item.numbers.size()
                                                                      : golden.item.strings.size();
  if (count == 0) return {};
  return {Block{0, count, {}, {}}};
}

struct Extreme {
  double error = 0.0;
  std::optional<std::uint64_t> at;
  double golden = 0.0, result = 0.0;
};

void CompareNumbers(const Values& golden, const Values& result, const Coordinates& coordinates,
                    ItemComparison& out) {
  const config::Tolerance t = *out.tolerance;
  Extreme max_abs, max_rel;
  std::vector<double> g_values, r_values;
  for (const Block& block : BlocksOf(golden)) {
    golden.Read(block, g_values);
    result.Read(block, r_values);
    for (std::uint64_t b = 0; b < block.size; ++b) {
      const std::uint64_t i = block.first + b;
      const double g = g_values[b];
      const double r = r_values[b];
      bool pass = false;
      if (std::isfinite(g) && std::isfinite(r)) {
        const double abs_error = std::abs(r - g);
        pass = abs_error <= t.atol + t.rtol * std::abs(g);
        if (abs_error > max_abs.error) max_abs = {abs_error, i, g, r};
        if (g != 0.0 && abs_error / std::abs(g) > max_rel.error) {
          max_rel = {abs_error / std::abs(g), i, g, r};
        }
      } else {
        pass = (std::isnan(g) && std::isnan(r)) || g == r;  // same infinity
        if (!pass) {
          ++out.nonfinite_failing;
          if (!out.first_nonfinite_failure) {
            out.first_nonfinite_failure =
                Locate(golden.item, i, g, r, std::abs(r - g), coordinates);
          }
        }
      }
      if (!pass) ++out.failing;
    }
    out.count += block.size;
  }
  const auto location = [&](const Extreme& e) {
    return Locate(golden.item, *e.at, e.golden, e.result, e.error, coordinates);
  };
  if (max_abs.at) out.max_abs_error = location(max_abs);
  if (max_rel.at) out.max_rel_error = location(max_rel);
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

void CompareStrings(const Values& golden, const Values& result, ItemComparison& out) {
  std::vector<std::string> g_values, r_values;
  for (const Block& block : BlocksOf(golden)) {
    golden.Read(block, g_values);
    result.Read(block, r_values);
    for (std::uint64_t b = 0; b < block.size; ++b) {
      if (g_values[b] == r_values[b]) continue;
      if (out.failing++ == 0) {
        out.first_difference =
            (golden.item.shape.empty() ? "" : "element " + std::to_string(block.first + b) + ": ") +
            FirstDifference(g_values[b], r_values[b]);
      }
    }
    out.count += block.size;
  }
}

// Both sides present with the same type and shape: the values, unless they are ignored.
void CompareValues(const ItemKey& key, const Values& golden, const Values& result,
                   const CompareOptions& options, const Coordinates& coordinates,
                   std::vector<std::string>& used, ItemComparison& out) {
  if (golden.item.object == ObjectKind::kGroup || golden.item.object == ObjectKind::kLink) {
    out.status = ItemStatus::kWithinTolerance;  // same kind and, for a link, the same target
    return;
  }
  if (IgnoredByDefault(key) || golden.item.kind == ValueKind::kOther) {
    out.status = ItemStatus::kIgnored;
    return;
  }
  if (golden.item.kind == ValueKind::kNumeric) {
    out.tolerance = ResolveTolerance(key, options, used);
    CompareNumbers(golden, result, coordinates, out);
  } else {
    CompareStrings(golden, result, out);
  }
  out.status = out.failing > 0 ? ItemStatus::kDiffers : ItemStatus::kWithinTolerance;
}

// Structure first (present on both sides, same type, same shape), then the values.
ItemComparison CompareItem(const ItemKey& key, const RunFileReader& golden_file,
                           const RunFileReader& result_file, const CompareOptions& options,
                           const Coordinates& coordinates, std::vector<std::string>& used) {
  const FileItems& golden = golden_file.items();
  const FileItems& result = result_file.items();
  ItemComparison out;
  out.path = ItemPath(key);
  out.is_attribute = !key.second.empty();
  const auto g = golden.find(key);
  const auto r = result.find(key);
  const StoredItem& either = (g != golden.end() ? g : r)->second;
  if (either.object == ObjectKind::kGroup) out.object_type = "group";
  if (either.object == ObjectKind::kLink) out.object_type = "link";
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
    CompareValues(key, {golden_file, key.first, g->second}, {result_file, key.first, r->second},
                  options, coordinates, used, out);
  }
  return out;
}

// A group is an item only where it is on one side alone: groups on both sides are the structure
// that the items' paths already show.
bool GroupOnBothSides(const ItemKey& key, const FileItems& golden, const FileItems& result) {
  const auto g = golden.find(key);
  const auto r = result.find(key);
  return g != golden.end() && r != result.end() && g->second.object == ObjectKind::kGroup &&
         r->second.object == ObjectKind::kGroup;
}

// The items of either file, sorted: each object followed by its attributes.
std::vector<ItemKey> UnionOfKeys(const FileItems& golden, const FileItems& result) {
  std::vector<ItemKey> keys;
  for (const auto& [key, item] : golden) {
    if (!GroupOnBothSides(key, golden, result)) keys.push_back(key);
  }
  for (const auto& [key, item] : result) {
    if (!golden.contains(key)) keys.push_back(key);
  }
  std::sort(keys.begin(), keys.end());
  return keys;
}

// The root attribute `output_level`, when it is one string.
std::optional<std::string> OutputLevel(const FileItems& items) {
  const auto it = items.find({"/", "output_level"});
  if (it == items.end() || it->second.kind != ValueKind::kString ||
      it->second.strings.size() != 1) {
    return std::nullopt;
  }
  return it->second.strings.front();
}

}  // namespace

CompareReport CompareRunFiles(const std::string& golden_path, const std::string& result_path,
                              const CompareOptions& options) {
  // Both files stay open for the whole comparison, under the one HDF5 lock of the process.
  const std::lock_guard<std::mutex> lock(common::hdf5::Hdf5Mutex());
  const RunFileReader golden_file(golden_path);
  const RunFileReader result_file(result_path);
  const FileItems& golden = golden_file.items();
  const FileItems& result = result_file.items();

  CompareReport report;
  report.golden_path = golden_path;
  report.result_path = result_path;
  report.golden_level = OutputLevel(golden);
  report.result_level = OutputLevel(result);
  report.defaults = options.defaults;
  const Coordinates coordinates{golden_file, LengthOf(golden, "/time"), LengthOf(golden, "/x"),
                                LengthOf(golden, "/y"), LengthOf(golden, "/frame_time")};
  std::vector<std::string> used;
  for (const ItemKey& key : UnionOfKeys(golden, result)) {
    report.items.push_back(CompareItem(key, golden_file, result_file, options, coordinates, used));
  }
  for (const auto& [path, tolerance] : options.tolerances) {
    if (std::find(used.begin(), used.end(), path) == used.end()) {
      report.unused_tolerances.push_back(path);
    }
  }
  return report;
}

}  // namespace curesim::io
