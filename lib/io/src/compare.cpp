// `curesim compare` (compare.hpp): reads every dataset and attribute of both files into memory,
// under the process-wide HDF5 lock shared with the writer (hdf5_lock.hpp), then compares them
// without HDF5. Run files are a few MB, so reading them whole is simpler than streaming.
//
// HDF5 iteration callbacks are C: they only collect names and never throw; the work (and every
// exception) happens after the iteration returns.

#include "curesim/io/compare.hpp"

#include <hdf5.h>
#include <hdf5_hl.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "curesim/config/load.hpp"
#include "hdf5_lock.hpp"
#include "hdf5_support.hpp"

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

// ---------------------------------------------------------------------------------------------
// Reading a file into memory

enum class ValueKind { kNumeric, kString, kOther };

struct StoredItem {
  ValueKind kind = ValueKind::kOther;
  std::string type_name;
  std::vector<std::uint64_t> shape;
  std::vector<double> numbers;
  std::vector<std::string> strings;
  std::vector<std::string> scales;  // per dimension: the path of the attached dimension scale
};

// (object path, attribute name): datasets have an empty attribute name, so that each object's
// attributes sort right after it.
using ItemKey = std::pair<std::string, std::string>;
using FileItems = std::map<ItemKey, StoredItem>;

std::string ItemPath(const ItemKey& key) {
  return key.second.empty() ? key.first : key.first + "@" + key.second;
}

using ReadFailure = internal::Hdf5Failure;
using internal::Check;
using internal::Handle;
using internal::QuietHdf5Errors;

// "float64", "int32", "uint8", "string", "fixed-string(16)", or the class for anything else.
std::pair<ValueKind, std::string> DescribeType(hid_t type) {
  const std::size_t bits = 8 * H5Tget_size(type);
  switch (H5Tget_class(type)) {
    case H5T_FLOAT:
      return {ValueKind::kNumeric, "float" + std::to_string(bits)};
    case H5T_INTEGER:
      return {ValueKind::kNumeric,
              (H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(bits)};
    case H5T_STRING:
      return {ValueKind::kString, H5Tis_variable_str(type) > 0
                                      ? std::string("string")
                                      : "fixed-string(" + std::to_string(bits / 8) + ")"};
    case H5T_COMPOUND:
      return {ValueKind::kOther, "compound"};
    case H5T_REFERENCE:
      return {ValueKind::kOther, "reference"};
    case H5T_VLEN:
      return {ValueKind::kOther, "vlen"};
    case H5T_ENUM:
      return {ValueKind::kOther, "enum"};
    case H5T_ARRAY:
      return {ValueKind::kOther, "array"};
    case H5T_OPAQUE:
      return {ValueKind::kOther, "opaque"};
    case H5T_BITFIELD:
      return {ValueKind::kOther, "bitfield"};
    default:
      return {ValueKind::kOther, "unknown"};
  }
}

std::pair<std::vector<std::uint64_t>, std::uint64_t> ShapeOf(hid_t space, const std::string& what) {
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0) internal::ThrowHdf5Failure("reading the rank of " + what);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) Check(H5Sget_simple_extent_dims(space, dims.data(), nullptr), "shape of " + what);
  const hssize_t points = H5Sget_simple_extent_npoints(space);
  if (points < 0) internal::ThrowHdf5Failure("size of " + what);
  return {std::vector<std::uint64_t>(dims.begin(), dims.end()), static_cast<std::uint64_t>(points)};
}

// Reads the values of a dataset or an attribute through `read(memory_type, buffer)`.
template <class Read>
void ReadValues(StoredItem& item, hid_t file_type, hid_t space, std::uint64_t count,
                const std::string& what, Read read) {
  if (count == 0 || item.kind == ValueKind::kOther) return;
  if (item.kind == ValueKind::kNumeric) {
    item.numbers.resize(count);
    Check(read(H5T_NATIVE_DOUBLE, item.numbers.data()), "reading " + what);
    return;
  }
  if (H5Tis_variable_str(file_type) > 0) {
    std::vector<char*> pointers(count, nullptr);
    Check(read(file_type, pointers.data()), "reading " + what);
    for (const char* p : pointers) item.strings.emplace_back(p ? p : "");
#if H5_VERSION_GE(1, 12, 0)
    H5Treclaim(file_type, space, H5P_DEFAULT, pointers.data());
#else
    H5Dvlen_reclaim(file_type, space, H5P_DEFAULT, pointers.data());
#endif
    return;
  }
  const std::size_t size = H5Tget_size(file_type);
  std::vector<char> bytes(count * size);
  Check(read(file_type, bytes.data()), "reading " + what);
  const bool space_padded = H5Tget_strpad(file_type) == H5T_STR_SPACEPAD;
  for (std::uint64_t i = 0; i < count; ++i) {
    std::string text(bytes.data() + i * size, size);
    if (const auto nul = text.find('\0'); nul != std::string::npos) text.resize(nul);
    if (space_padded) text.erase(text.find_last_not_of(' ') + 1);
    item.strings.push_back(std::move(text));
  }
}

std::vector<std::string> AttributeNames(hid_t object, const std::string& what) {
  std::vector<std::string> names;
  hsize_t index = 0;
  Check(H5Aiterate2(
            object, H5_INDEX_NAME, H5_ITER_INC, &index,
            [](hid_t, const char* name, const H5A_info_t*, void* data) -> herr_t {
              try {
                static_cast<std::vector<std::string>*>(data)->push_back(name);
                return 0;
              } catch (...) {
                return -1;
              }
            },
            &names),
        "listing the attributes of " + what);
  return names;
}

void ReadAttributes(hid_t object, const std::string& object_path, FileItems& items) {
  for (const std::string& name : AttributeNames(object, object_path)) {
    const std::string what = "attribute " + object_path + "@" + name;
    const Handle attribute(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose, "opening " + what);
    const Handle type(H5Aget_type(attribute.get()), H5Tclose, "reading the type of " + what);
    const auto [kind, type_name] = DescribeType(type.get());
    if (kind == ValueKind::kOther) continue;  // dimension-scale bookkeeping: object references
    const Handle space(H5Aget_space(attribute.get()), H5Sclose, "reading the shape of " + what);
    StoredItem item;
    item.kind = kind;
    item.type_name = type_name;
    std::uint64_t count = 0;
    std::tie(item.shape, count) = ShapeOf(space.get(), what);
    ReadValues(item, type.get(), space.get(), count, what, [&](hid_t memory_type, void* buffer) {
      return H5Aread(attribute.get(), memory_type, buffer);
    });
    items[{object_path, name}] = std::move(item);
  }
}

// The path of the first dimension scale attached to each dimension ("" if none).
std::vector<std::string> AttachedScales(hid_t dataset, std::size_t rank) {
  std::vector<std::string> scales(rank);
  if (H5DSis_scale(dataset) > 0) {
    // A scale is its own coordinate: /time's value at k is the time at k.
    char name[512] = {};
    if (rank == 1 && H5Iget_name(dataset, name, sizeof name) > 0) scales[0] = name;
    return scales;
  }
  for (unsigned d = 0; d < rank; ++d) {
    if (H5DSget_num_scales(dataset, d) <= 0) continue;
    std::string path;
    H5DSiterate_scales(
        dataset, d, nullptr,
        [](hid_t, unsigned, hid_t scale, void* data) -> herr_t {
          char name[512] = {};
          if (H5Iget_name(scale, name, sizeof name) <= 0) return 0;
          try {
            *static_cast<std::string*>(data) = name;
          } catch (...) {
            return -1;
          }
          return 1;  // the first one is enough
        },
        &path);
    H5Eclear2(H5E_DEFAULT);
    scales[d] = path;
  }
  return scales;
}

void ReadDataset(hid_t file, const std::string& path, FileItems& items) {
  const std::string what = "dataset " + path;
  const Handle dataset(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose, "opening " + what);
  const Handle type(H5Dget_type(dataset.get()), H5Tclose, "reading the type of " + what);
  const Handle space(H5Dget_space(dataset.get()), H5Sclose, "reading the shape of " + what);
  StoredItem item;
  std::tie(item.kind, item.type_name) = DescribeType(type.get());
  std::uint64_t count = 0;
  std::tie(item.shape, count) = ShapeOf(space.get(), what);
  ReadValues(item, type.get(), space.get(), count, what, [&](hid_t memory_type, void* buffer) {
    return H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
  });
  item.scales = AttachedScales(dataset.get(), item.shape.size());
  items[{path, ""}] = std::move(item);
  ReadAttributes(dataset.get(), path, items);
}

// Absolute paths of every group and dataset below the root, in name order.
std::vector<std::pair<std::string, H5I_type_t>> ListObjects(hid_t file) {
  std::vector<std::pair<std::string, H5I_type_t>> objects;
  Check(H5Lvisit(
            file, H5_INDEX_NAME, H5_ITER_INC,
            [](hid_t group, const char* name, const H5L_info_t* info, void* data) -> herr_t {
              if (info->type != H5L_TYPE_HARD) return 0;  // soft and external links: not followed
              const hid_t object = H5Oopen(group, name, H5P_DEFAULT);
              if (object < 0) return -1;
              const H5I_type_t type = H5Iget_type(object);
              H5Oclose(object);
              try {
                static_cast<std::vector<std::pair<std::string, H5I_type_t>>*>(data)->emplace_back(
                    "/" + std::string(name), type);
                return 0;
              } catch (...) {
                return -1;
              }
            },
            &objects),
        "listing the objects of the file");
  return objects;
}

FileItems ReadItems(const std::string& path) {
  const auto input_error = [&](const std::string& message) {
    return common::InputError({{path, 0, 0, "", message}});
  };
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw input_error("no such file");
  if (std::filesystem::is_directory(path, error)) throw input_error("is a directory, not a file");

  const std::lock_guard<std::mutex> lock(internal::Hdf5Mutex());
  const QuietHdf5Errors quiet;
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw input_error("not an HDF5 file");
  }
  try {
    FileItems items;
    const Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "opening");
    {
      const Handle root(H5Gopen2(file.get(), "/", H5P_DEFAULT), H5Gclose, "opening /");
      ReadAttributes(root.get(), "/", items);
    }
    for (const auto& [object_path, type] : ListObjects(file.get())) {
      if (type == H5I_DATASET) {
        ReadDataset(file.get(), object_path, items);
      } else if (type == H5I_GROUP) {
        const Handle group(H5Gopen2(file.get(), object_path.c_str(), H5P_DEFAULT), H5Gclose,
                           "opening group " + object_path);
        ReadAttributes(group.get(), object_path, items);
      }
    }
    return items;
  } catch (const ReadFailure& e) {
    throw input_error(std::string("cannot read: ") + e.what());
  }
}

// ---------------------------------------------------------------------------------------------
// Comparing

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

}  // namespace

CompareReport CompareRunFiles(const std::string& golden_path, const std::string& result_path,
                              const CompareOptions& options) {
  const FileItems golden = ReadItems(golden_path);
  const FileItems result = ReadItems(result_path);

  CompareReport report;
  report.golden_path = golden_path;
  report.result_path = result_path;
  report.defaults = options.defaults;
  const Coordinates coordinates{NumbersOf(golden, "/time"), NumbersOf(golden, "/x")};
  std::vector<std::string> used;

  std::vector<ItemKey> keys;
  for (const auto& [key, item] : golden) keys.push_back(key);
  for (const auto& [key, item] : result) {
    if (!golden.contains(key)) keys.push_back(key);
  }
  std::sort(keys.begin(), keys.end());

  for (const ItemKey& key : keys) {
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
    } else {
      const StoredItem& gi = g->second;
      const StoredItem& ri = r->second;
      if (gi.type_name != ri.type_name) {
        out.status = ItemStatus::kTypeMismatch;
      } else if (gi.shape != ri.shape) {
        out.status = ItemStatus::kShapeMismatch;
      } else if (IgnoredByDefault(key) || gi.kind == ValueKind::kOther) {
        out.status = ItemStatus::kIgnored;
      } else {
        if (gi.kind == ValueKind::kNumeric) {
          out.tolerance = ResolveTolerance(key, options, used);
          CompareNumbers(gi, ri, coordinates, out);
        } else {
          CompareStrings(gi, ri, out);
        }
        out.status = out.failing > 0 ? ItemStatus::kDiffers : ItemStatus::kWithinTolerance;
      }
    }
    report.items.push_back(std::move(out));
  }

  for (const auto& [path, tolerance] : options.tolerances) {
    if (std::find(used.begin(), used.end(), path) == used.end()) {
      report.unused_tolerances.push_back(path);
    }
  }
  return report;
}

// ---------------------------------------------------------------------------------------------
// Human report

namespace {

std::string Format(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

std::string Shape(const std::vector<std::uint64_t>& shape) {
  if (shape.empty()) return "scalar";
  std::string out;
  for (std::uint64_t d : shape) out += (out.empty() ? "" : " x ") + std::to_string(d);
  return out;
}

std::string Where(const ValueLocation& l) {
  std::string out;
  if (l.time_s) out += "t=" + Format("%.6g", *l.time_s) + " s";
  if (l.x_m) out += (out.empty() ? "" : ", ") + std::string("x=") + Format("%.6g", *l.x_m) + " m";
  if (out.empty() && !l.index.empty()) {
    for (std::uint64_t i : l.index) out += (out.empty() ? "[" : ", ") + std::to_string(i);
    out += "]";
  }
  return out;
}

std::string Error(const std::optional<ValueLocation>& l) {
  if (!l) return "0";
  const std::string where = Where(*l);
  return Format("%.3g", l->error) + (where.empty() ? "" : " at " + where);
}

std::string PadRight(std::string text, std::size_t width) {
  if (text.size() < width) text.append(width - text.size(), ' ');
  return text;
}

std::string Table(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> widths;
  for (const auto& row : rows) {
    widths.resize(std::max(widths.size(), row.size()));
    for (std::size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], row[c].size());
  }
  std::string out;
  for (const auto& row : rows) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      line += c + 1 < row.size() ? PadRight(row[c], widths[c] + 2) : row[c];
    }
    out += line + "\n";
  }
  return out;
}

}  // namespace

std::string FormatCompareTable(const CompareReport& report) {
  std::string out = "golden  " + report.golden_path + "\nresult  " + report.result_path +
                    "\npass    |r - g| <= atol + rtol*|g|, rtol and atol per item below (rtol " +
                    Format("%g", report.defaults.rtol) + ", atol " +
                    Format("%g", report.defaults.atol) + " where no tolerance entry applies)\n";

  std::vector<std::vector<std::string>> structure;
  for (const ItemComparison& item : report.items) {
    const std::string golden = item.golden_type + " " + Shape(item.golden_shape);
    const std::string result = item.result_type + " " + Shape(item.result_shape);
    switch (item.status) {
      case ItemStatus::kMissingInResult:
        structure.push_back({"MISSING", item.path, "in result (golden: " + golden + ")"});
        break;
      case ItemStatus::kMissingInGolden:
        structure.push_back({"EXTRA", item.path, "not in golden (result: " + result + ")"});
        break;
      case ItemStatus::kShapeMismatch:
      case ItemStatus::kTypeMismatch:
        structure.push_back({item.status == ItemStatus::kShapeMismatch ? "SHAPE" : "DTYPE",
                             item.path, "golden " + golden + ", result " + result});
        break;
      default:
        break;
    }
  }
  if (!structure.empty()) out += "\nstructure\n" + Table(structure);

  std::vector<std::vector<std::string>> numbers{
      {"status", "item", "failing", "max abs error", "max rel error", "rtol", "atol"}};
  std::vector<std::vector<std::string>> strings;
  std::size_t equal_strings = 0;
  std::string ignored;
  for (const ItemComparison& item : report.items) {
    if (item.status == ItemStatus::kIgnored) {
      ignored += (ignored.empty() ? "" : ", ") + item.path;
      continue;
    }
    if (item.status != ItemStatus::kWithinTolerance && item.status != ItemStatus::kDiffers) {
      continue;
    }
    const std::string status = item.status == ItemStatus::kDiffers ? "DIFFERS" : "ok";
    if (!item.tolerance) {
      if (item.status == ItemStatus::kDiffers) {
        strings.push_back({status, item.path, item.first_difference});
      } else {
        ++equal_strings;
      }
      continue;
    }
    std::string failing = std::to_string(item.failing) + " of " + std::to_string(item.count);
    if (item.failing > 0) failing += " (" + Format("%.3g", 100.0 * item.FailingFraction()) + "%)";
    if (item.nonfinite_failing > 0) {
      failing += ", " + std::to_string(item.nonfinite_failing) + " non-finite, first at " +
                 Where(*item.first_nonfinite_failure) + ": golden " +
                 Format("%g", item.first_nonfinite_failure->golden) + ", result " +
                 Format("%g", item.first_nonfinite_failure->result);
    }
    numbers.push_back({status, item.path, failing, Error(item.max_abs_error),
                       Error(item.max_rel_error), Format("%g", item.tolerance->rtol),
                       Format("%g", item.tolerance->atol)});
  }
  out += "\n" + Table(numbers);
  if (!strings.empty()) out += "\n" + Table(strings);
  out += "\n" + std::to_string(equal_strings) + " string items equal\n";
  if (!ignored.empty()) out += "ignored (provenance, timing): " + ignored + "\n";
  for (const std::string& path : report.unused_tolerances) {
    out += "note: tolerance entry " + path + " matches no numeric item\n";
  }

  const std::size_t differing = report.DifferingCount();
  if (differing == 0) {
    out += "\nwithin tolerance: " + std::to_string(report.items.size()) + " items\n";
  } else {
    std::string names;
    for (const ItemComparison& item : report.items) {
      if (!item.Passed()) names += (names.empty() ? "" : ", ") + item.path;
    }
    out += "\nDIFFERS: " + std::to_string(differing) + " of " +
           std::to_string(report.items.size()) + " items: " + names + "\n";
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// JSON report

namespace {

std::string JsonString(std::string_view text) {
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
          char buffer[8];
          std::snprintf(buffer, sizeof buffer, "\\u%04x", static_cast<unsigned>(c));
          out += buffer;
        } else {
          out += c;  // UTF-8 passes through
        }
    }
  }
  return out + "\"";
}

// Shortest text that reads back as the same double.
std::string JsonNumber(double value) {
  if (std::isnan(value)) return "\"nan\"";
  if (std::isinf(value)) return value > 0 ? "\"inf\"" : "\"-inf\"";
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string JsonOptional(const std::optional<double>& value) {
  return value ? JsonNumber(*value) : "null";
}

std::string JsonShape(const std::vector<std::uint64_t>& shape) {
  std::string out = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    out += (i > 0 ? ", " : "") + std::to_string(shape[i]);
  }
  return out + "]";
}

std::string JsonLocation(const std::optional<ValueLocation>& l) {
  if (!l) return "null";
  return "{\"value\": " + JsonNumber(l->error) + ", \"index\": " + JsonShape(l->index) +
         ", \"time\": " + JsonOptional(l->time_s) + ", \"x\": " + JsonOptional(l->x_m) +
         ", \"golden\": " + JsonNumber(l->golden) + ", \"result\": " + JsonNumber(l->result) + "}";
}

std::string JsonTolerance(const config::Tolerance& t) {
  return "{\"rtol\": " + JsonNumber(t.rtol) + ", \"atol\": " + JsonNumber(t.atol) + "}";
}

}  // namespace

std::string FormatCompareJson(const CompareReport& report) {
  std::string out = "{\n";
  out += "  \"format\": \"curesim-compare\",\n  \"version\": 1,\n";
  out += "  \"golden\": " + JsonString(report.golden_path) + ",\n";
  out += "  \"result\": " + JsonString(report.result_path) + ",\n";
  out += std::string("  \"verdict\": ") +
         (report.Differs() ? "\"differs\"" : "\"within_tolerance\"") + ",\n";
  out += "  \"default_tolerance\": " + JsonTolerance(report.defaults) + ",\n";
  out += "  \"items_compared\": " + std::to_string(report.items.size()) + ",\n";
  out += "  \"items_differing\": " + std::to_string(report.DifferingCount()) + ",\n";
  out += "  \"items\": [";
  for (std::size_t i = 0; i < report.items.size(); ++i) {
    const ItemComparison& item = report.items[i];
    out += i > 0 ? ",\n" : "\n";
    out += "    {\"path\": " + JsonString(item.path) +
           ", \"kind\": " + (item.is_attribute ? "\"attribute\"" : "\"dataset\"") +
           ", \"status\": " + JsonString(ToString(item.status)) + ", \"dtype\": {\"golden\": " +
           (item.golden_type.empty() ? "null" : JsonString(item.golden_type)) +
           ", \"result\": " + (item.result_type.empty() ? "null" : JsonString(item.result_type)) +
           "}, \"shape\": {\"golden\": " +
           (item.golden_type.empty() ? "null" : JsonShape(item.golden_shape)) +
           ", \"result\": " + (item.result_type.empty() ? "null" : JsonShape(item.result_shape)) +
           "}, \"tolerance\": " + (item.tolerance ? JsonTolerance(*item.tolerance) : "null") +
           ", \"count\": " + std::to_string(item.count) +
           ", \"failing\": " + std::to_string(item.failing) +
           ", \"failing_fraction\": " + JsonNumber(item.FailingFraction()) +
           ", \"nonfinite_failing\": " + std::to_string(item.nonfinite_failing) +
           ", \"max_abs_error\": " + JsonLocation(item.max_abs_error) +
           ", \"max_rel_error\": " + JsonLocation(item.max_rel_error) +
           ", \"first_nonfinite_failure\": " + JsonLocation(item.first_nonfinite_failure) +
           ", \"first_difference\": " +
           (item.first_difference.empty() ? "null" : JsonString(item.first_difference)) + "}";
  }
  out += "\n  ],\n  \"unused_tolerances\": [";
  for (std::size_t i = 0; i < report.unused_tolerances.size(); ++i) {
    out += (i > 0 ? ", " : "") + JsonString(report.unused_tolerances[i]);
  }
  return out + "]\n}\n";
}

}  // namespace curesim::io
