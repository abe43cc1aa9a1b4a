#pragma once
// Whether the processor has AVX2, for the plan's kernels that run in AVX registers where it has
// (NormalMatrix, ScanPlanner's exposures, the NNLS factor). They are compiled without FMA, so
// each product is rounded before its sum as on SSE2, and the numbers are the same either way.
// Each takes its path as a parameter too (normal_matrix.hpp, plan_kernels.hpp), so that a test can
// compare the two exactly.

namespace curesim::control {

inline bool HasAvx2() {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2;
}

enum class SimdPath { kAvx2, kSse2 };

// AVX2 where the processor has it, else SSE2.
inline SimdPath FastestSimdPath() { return HasAvx2() ? SimdPath::kAvx2 : SimdPath::kSse2; }

}  // namespace curesim::control
