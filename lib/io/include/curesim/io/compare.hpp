#pragma once
// `curesim compare GOLDEN RESULT`: a run file against a golden run file, structure first, then
// values (the command line, the tolerance file and the JSON schema are in the README, "Comparing
// runs").
//
// An *item* is a dataset or an attribute, named by its path: datasets as `/plant/cure`,
// attributes as OBJECT@NAME (`/metrics@energy`, `/@status`, `/plant/cure@units`). Every item of
// either file is checked:
//
// 1. Structure. An item on one side only, or with another shape or element type on the other side
//    (float64, int32, string, ...), is reported as such and its values are not compared.
// 2. Numbers, element by element, with the tolerance of the item (tolerances.hpp):
//
//        |r - g| <= atol + rtol * |g|
//
//    NaN against NaN is equal, an infinity against the same infinity is equal; any other pair with
//    a non-finite side fails whatever the tolerance (a non-finite result where the golden is finite
//    always fails). Integers are read as doubles (exact up to 2^53).
// 3. Strings (datasets and attributes): exactly.
//
// 4. Groups and links: a group on one side only, and any soft, external or user-defined link (never
//    followed), are items too, of type `group` or `soft link to /x` (`external link to FILE:/x`):
//    missing on a side, or a link with another target (a dtype mismatch), differs. Groups on both
//    sides are not items.
//
// Memory is bounded whatever the files hold: datasets are compared block by block (about 2^20
// values per side at a time, whole chunks where they fit), not read whole.
//
// Ignored by default: structure is checked, values are not. The provenance attributes of `/`
// (created, host, git_commit, command_line, software_version) and the wall-clock timing
// (`/controller/solve_time`, `/metrics@solve_time_*`). Not compared at all: attributes that are
// neither numbers nor strings, i.e. HDF5's dimension-scale bookkeeping (DIMENSION_LIST,
// REFERENCE_LIST hold object references, which differ between any two files).
//
// Files of two output levels (the root attribute `output_level`) compare like any two files: what
// one level writes and the other does not is MISSING or EXTRA, and the report says first that the
// levels differ.
//
// Failure channels: a file that is missing, unreadable or not HDF5 throws common::InputError (the
// CLI's exit 2); files that differ are a report whose Differs() is true (exit 1), not an error.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "curesim/config/tolerances.hpp"

namespace curesim::io {

enum class ItemStatus {
  kWithinTolerance,  // numbers within tolerance, strings equal
  kDiffers,
  kMissingInResult,
  kMissingInGolden,
  kShapeMismatch,
  kTypeMismatch,
  kIgnored,  // provenance, timing, or an element type that is neither numbers nor strings
};

// "ok", "differs", "missing_in_result", "missing_in_golden", "shape_mismatch", "dtype_mismatch",
// "ignored": the `status` of the JSON report.
std::string_view ToString(ItemStatus status);

// Where an extreme error occurs.
struct ValueLocation {
  std::vector<std::uint64_t> index;  // one per dimension, row-major; empty for a scalar
  std::optional<double> time_s;      // golden /time at the index along a dimension /time scales
  std::optional<double> x_m;         // golden /x likewise
  std::optional<double> y_m;         // golden /y likewise (a panel's file)
  double golden = 0.0;
  double result = 0.0;
  double error = 0.0;  // |r - g| or |r - g| / |g|, whichever this location is the maximum of
};

struct ItemComparison {
  std::string path;
  bool is_attribute = false;
  std::string object_type;  // "group" or "link" for those items (4. above); empty otherwise
  ItemStatus status = ItemStatus::kWithinTolerance;
  std::string golden_type, result_type;  // "float64", "int32", "string", ...; empty if missing
  std::vector<std::uint64_t> golden_shape, result_shape;  // empty for a scalar
  std::optional<config::Tolerance> tolerance;             // numeric items whose values are compared

  std::uint64_t count = 0;              // elements compared
  std::uint64_t failing = 0;            // of them, outside tolerance (or unequal strings)
  std::uint64_t nonfinite_failing = 0;  // of the failing, those with a non-finite side
  // Over the elements finite on both sides, when not zero; the relative error over golden != 0.
  std::optional<ValueLocation> max_abs_error, max_rel_error;
  std::optional<ValueLocation> first_nonfinite_failure;
  std::string first_difference;  // strings: the first differing element and line, quoted

  bool Passed() const {
    return status == ItemStatus::kWithinTolerance || status == ItemStatus::kIgnored;
  }
  double FailingFraction() const {
    return count == 0 ? 0.0 : static_cast<double>(failing) / static_cast<double>(count);
  }
};

struct CompareOptions {
  config::Tolerance defaults;         // for what the table does not cover
  config::ToleranceTable tolerances;  // per path (tolerances.hpp)
};

struct CompareReport {
  std::string golden_path, result_path;
  // The root attribute `output_level` of each file (`full`, `final`, `metrics`); nothing where a
  // file has none (a file written before output levels, which is a full one, or another writer's).
  std::optional<std::string> golden_level, result_level;
  config::Tolerance defaults;
  std::vector<ItemComparison> items;           // by object path, each object's attributes after it
  std::vector<std::string> unused_tolerances;  // table entries that matched no numeric item

  bool Differs() const;
  std::size_t DifferingCount() const;
};

// Reads both files (under the process-wide HDF5 lock) and compares them. Throws common::InputError
// naming the file when one is missing, unreadable or not HDF5.
CompareReport CompareRunFiles(const std::string& golden_path, const std::string& result_path,
                              const CompareOptions& options = {});

// The human report: structure problems, a table of every numeric item, differing strings, what was
// ignored, and a verdict line.
std::string FormatCompareTable(const CompareReport& report);

// The JSON report (schema "curesim-compare", version 1, in the README). Non-finite numbers are
// written as the strings "nan", "inf", "-inf"; absent values as null.
std::string FormatCompareJson(const CompareReport& report);

}  // namespace curesim::io
