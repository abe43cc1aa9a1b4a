#pragma once
// Tolerances of `curesim compare` and the tolerance file that sets them per dataset.
//
// A result value r passes against its golden value g when
//
//     |r - g| <= atol + rtol * |g|                                   (numpy.isclose, h5diff)
//
// The tolerance file is a YAML mapping from a path to `{rtol, atol}` (either may be omitted):
//
//     /plant/temperature: {rtol: 1.0e-9, atol: 1.0e-6}   # a dataset
//     /plant:             {rtol: 1.0e-6}                 # every dataset under the group /plant
//     /metrics@energy:    {rtol: 1.0e-6}                 # one attribute (OBJECT@NAME)
//     /:                  {rtol: 1.0e-6, atol: 1.0e-9}   # everything not covered otherwise
//
// Each of rtol and atol is taken from the most specific entry that gives it (the item's own path,
// then its parent groups up to `/`), else from the defaults (`curesim compare --rtol/--atol`).
// Loading is strict like the scenario file: unknown keys, duplicate paths, relative paths and
// negative or non-finite values are errors with FILE:LINE:COL.

#include <map>
#include <optional>
#include <string>

#include "curesim/config/load.hpp"  // InputError

namespace curesim::config {

// Defaults: tight enough that any change of model, controller or estimator shows, loose enough
// for the rounding of a reordered sum (about 1e-16 relative) to pass.
inline constexpr double kDefaultRelativeTolerance = 1e-9;
inline constexpr double kDefaultAbsoluteTolerance = 1e-12;

struct Tolerance {
  double rtol = kDefaultRelativeTolerance;
  double atol = kDefaultAbsoluteTolerance;
};

// One entry of a tolerance file: what it sets.
struct ToleranceOverride {
  std::optional<double> rtol;
  std::optional<double> atol;
};

// Path (`/plant/cure`, `/plant`, `/metrics@energy`, `/`) -> what the file sets for it.
using ToleranceTable = std::map<std::string, ToleranceOverride>;

// Throws InputError (every problem, with positions). An empty file is an empty table.
ToleranceTable LoadToleranceFile(const std::string& path);
ToleranceTable LoadToleranceText(const std::string& text, const std::string& file_name);

}  // namespace curesim::config
