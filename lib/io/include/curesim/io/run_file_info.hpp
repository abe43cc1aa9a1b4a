#pragma once
// What a sweep needs to know of a run file already on disk (`curesim sweep --resume`, `--collect`):
// its root `status`, the resolved scenario it was run with (/input/scenario) and its /metrics.
// Only the few objects named here are read, not the datasets.

#include <map>
#include <optional>
#include <string>

namespace curesim::io {

struct RunFileInfo {
  std::string status;                     // the root attribute `status`: `complete`, or why not
  std::string scenario_yaml;              // /input/scenario
  std::map<std::string, double> metrics;  // every attribute of /metrics
};

// Reads `path` under the process-wide HDF5 lock. Returns nothing when there is no file there, or
// it is not a readable run file (not HDF5, no status or scenario): for a sweep, such a run has not
// been done.
std::optional<RunFileInfo> ReadRunFileInfo(const std::string& path);

}  // namespace curesim::io
