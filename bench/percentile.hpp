#pragma once
// The q-quantile (nearest rank) of a sample of timings, for the benchmarks' summaries.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace curesim::bench {

inline double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(rank == 0 ? 0 : rank - 1, v.size() - 1)];
}

}  // namespace curesim::bench
