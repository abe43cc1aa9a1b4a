#pragma once
// Whether the processor has AVX2, for the kernels that run in AVX registers where it has (the
// plan's NormalMatrix, exposures and NNLS factor, the QP's cost coupling, the DEKF's prediction).
// They are compiled without FMA (`target("avx2")` does not enable it), so each product is rounded
// before its sum as on SSE2, and the numbers are the same either way. The plan's and the QP's
// kernels take their path as a parameter too, so that a test can compare the two exactly.

namespace curesim::common {

inline bool HasAvx2() {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2;
}

enum class SimdPath { kAvx2, kSse2 };

// AVX2 where the processor has it, else SSE2.
inline SimdPath FastestSimdPath() { return HasAvx2() ? SimdPath::kAvx2 : SimdPath::kSse2; }

}  // namespace curesim::common
