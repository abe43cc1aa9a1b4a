#pragma once
// exp(x) and F(y) = (1 - e^-y) / y by their Taylor series, for small arguments: the DEKF's
// substeps (docs/estimator.md section 2.2) and the plan's bleaching factors (docs/mpc.md
// section 8). Arithmetic alone, no call of the library's exp or expm1, so that a loop across
// cells that evaluates them compiles to vector code.
//
//   exp(x) = sum_k x^k / k!,             |x| <= kSmallArgument, to degree 9:
//            remainder <= |x|^10 / 10! e^|x| < 2.6e-19 (0.002 ulp at 1);
//   F(y)   = sum_k (-y)^k / (k + 1)!,    0 <= y <= kSmallArgument, to degree 8:
//            remainder <= y^9 / 10! < 1.6e-18 (0.01 ulp at 1).
//
// Evaluated by Horner's rule, both are within an ulp of the exact value, as close as the
// library's (tested against std::exp and plant::OneMinusExpOverY).

namespace curesim::plant {

inline constexpr double kSmallArgument = 1.0 / 16.0;

// Both are always inlined: an AVX2 kernel (compiled with the avx2 target attribute) evaluates them
// on AVX vectors, and an out-of-line copy, compiled without AVX, would take its vector argument by
// another ABI than the kernel passes it (as in an unoptimised build).

// exp(x) for |x| <= kSmallArgument; T a double, an Eigen array (coefficient-wise) or a vector.
template <typename T>
[[gnu::always_inline]] inline T ExpOfSmall(const T& x) {
  constexpr double c2 = 1.0 / 2, c3 = 1.0 / 6, c4 = 1.0 / 24, c5 = 1.0 / 120, c6 = 1.0 / 720,
                   c7 = 1.0 / 5040, c8 = 1.0 / 40320, c9 = 1.0 / 362880;
  // One expression, so that on an array it is one loop.
  return (
      ((((((((c9 * x + c8) * x + c7) * x + c6) * x + c5) * x + c4) * x + c3) * x + c2) * x + 1.0) *
          x +
      1.0);
}

// F(y) = (1 - e^-y) / y for 0 <= y <= kSmallArgument; T as above.
template <typename T>
[[gnu::always_inline]] inline T OneMinusExpOverYOfSmall(const T& y) {
  constexpr double c1 = -1.0 / 2, c2 = 1.0 / 6, c3 = -1.0 / 24, c4 = 1.0 / 120, c5 = -1.0 / 720,
                   c6 = 1.0 / 5040, c7 = -1.0 / 40320, c8 = 1.0 / 362880;
  return ((((((((c8 * y + c7) * y + c6) * y + c5) * y + c4) * y + c3) * y + c2) * y + c1) * y +
          1.0);
}

}  // namespace curesim::plant
