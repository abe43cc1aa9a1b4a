#pragma once
// Chi-square distribution for consistency tests (NEES): the regularised lower incomplete gamma
// function P(a, x) by its series (x < a + 1) or continued fraction (Numerical Recipes, 6.2), and
// quantiles by bisection. Accurate to ~1e-12 relative, far below what a NEES bound needs.
#include <cmath>
#include <limits>
#include <stdexcept>

namespace curesim::testing {

inline double RegularisedLowerGamma(double a, double x) {
  if (x <= 0.0) return 0.0;
  const double log_prefactor = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1.0) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 100000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return sum * std::exp(log_prefactor);
  }
  // Lentz's continued fraction for Q(a, x).
  const double tiny = std::numeric_limits<double>::min() / std::numeric_limits<double>::epsilon();
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return 1.0 - std::exp(log_prefactor) * h;
}

// P(X <= x) for X ~ chi-square with `dof` degrees of freedom.
inline double ChiSquareCdf(double x, double dof) {
  return RegularisedLowerGamma(0.5 * dof, 0.5 * x);
}

// The x with ChiSquareCdf(x, dof) = p, 0 < p < 1.
inline double ChiSquareQuantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0)) throw std::invalid_argument("ChiSquareQuantile: p must be in (0, 1)");
  double lo = 0.0, hi = dof + 10.0 * std::sqrt(2.0 * dof) + 10.0;
  while (ChiSquareCdf(hi, dof) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ChiSquareCdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace curesim::testing
