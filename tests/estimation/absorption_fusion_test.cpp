// The spatial fusion of the cells' absorption estimates: the tridiagonal inverse against dense
// Eigen, the fused field as the exact minimiser of its objective (its optimality conditions), scale
// invariance, the maximum principle, and what it buys on a noisy piecewise constant panel with
// ramps like scenario 3's.
#include "curesim/estimation/absorption_fusion.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "curesim/common/gaussian_noise.hpp"

namespace curesim::estimation {
namespace {

// A symmetric, diagonally dominant (so positive-definite) tridiagonal matrix.
struct Tridiagonal {
  Eigen::VectorXd diagonal, off;
  Eigen::MatrixXd Dense() const {
    const Eigen::Index n = diagonal.size();
    Eigen::MatrixXd a = diagonal.asDiagonal();
    for (Eigen::Index j = 0; j + 1 < n; ++j) a(j, j + 1) = a(j + 1, j) = off[j];
    return a;
  }
};
Tridiagonal RandomTridiagonal(Eigen::Index n, std::uint64_t seed) {
  common::GaussianNoise noise(seed);
  Tridiagonal t{Eigen::VectorXd(n), Eigen::VectorXd(n - 1)};
  for (Eigen::Index j = 0; j + 1 < n; ++j) t.off[j] = -std::exp(3.0 * noise.Next());
  for (Eigen::Index j = 0; j < n; ++j) {
    const double left = j > 0 ? std::abs(t.off[j - 1]) : 0.0;
    const double right = j + 1 < n ? std::abs(t.off[j]) : 0.0;
    t.diagonal[j] = left + right + std::exp(noise.Next());
  }
  return t;
}

TEST(AbsorptionFusion, TridiagonalInverseDiagonalEqualsDenseAlgebra) {
  for (const Eigen::Index n : {2, 3, 17, 140}) {
    const Tridiagonal t = RandomTridiagonal(n, 7 + n);
    const Eigen::MatrixXd a = t.Dense();
    const Eigen::VectorXd inverse = a.inverse().diagonal();
    const Eigen::VectorXd fast = TridiagonalInverseDiagonal(t.diagonal, t.off);
    for (Eigen::Index j = 0; j < n; ++j) {
      EXPECT_NEAR(fast[j], inverse[j], 1e-12 * inverse[j]) << n << " cell " << j;
    }
  }
}

// Scenario 3's shape at 1 cm cells: 1.0, a 2-cell ramp to 0.6 for 20 cells, ramp back, 1.0, a
// ramp to 1.4 for 20 cells, ramp back, 1.0.
Eigen::VectorXd RampedZones() {
  Eigen::VectorXd eta = Eigen::VectorXd::Ones(100);
  eta.segment(20, 2) << 0.9, 0.7;
  eta.segment(22, 20).setConstant(0.6);
  eta.segment(42, 2) << 0.7, 0.9;
  eta.segment(60, 2) << 1.1, 1.3;
  eta.segment(62, 20).setConstant(1.4);
  eta.segment(82, 2) << 1.3, 1.1;
  return eta;
}

struct NoisyField {
  Eigen::VectorXd local, variance;
};
// Local estimates with relative std `rel_std`, as the cells' own filters give them.
NoisyField Noisy(const Eigen::VectorXd& truth, double rel_std, std::uint64_t seed) {
  common::GaussianNoise noise(seed);
  NoisyField f{truth, truth};
  for (Eigen::Index j = 0; j < truth.size(); ++j) {
    f.local[j] = truth[j] * (1.0 + rel_std * noise.Next());
    f.variance[j] = std::pow(rel_std * f.local[j], 2);
  }
  return f;
}

// J(l) = sum_j w_j (l_j - y_j)^2 / 2 + lambda sum_j |l_(j+1) - l_j| (w = 1 / V, y = ln eta^) is
// convex, so l is its minimiser iff 0 is in its subdifferential: with the partial sums
// s_k = sum_(j<=k) w_j (l_j - y_j), |s_k| <= lambda for every difference k, s_k = lambda sign(d_k)
// where d_k = l_(k+1) - l_k != 0, and s_N = 0. Returns the largest violation, relative to lambda.
double OptimalityViolation(const Eigen::VectorXd& l, const NoisyField& f, double lambda) {
  double s = 0.0, violation = 0.0;
  for (Eigen::Index k = 0; k < l.size(); ++k) {
    const double w = f.local[k] * f.local[k] / f.variance[k];
    s += w * (l[k] - std::log(f.local[k]));
    if (k + 1 == l.size()) break;
    const double d = l[k + 1] - l[k];
    // A flat segment's differences are 0 up to the round trip through eta = exp(l).
    violation =
        std::max(violation, std::abs(d) < 1e-12 ? std::abs(s) - lambda
                                                : std::abs(s - lambda * (d > 0.0 ? 1.0 : -1.0)));
  }
  return std::max(violation, std::abs(s)) / lambda;
}

TEST(AbsorptionFusion, FusedFieldIsTheExactMinimiserOfItsObjective) {
  // Scenario 3's shape, and random short fields of random weights and spread.
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const NoisyField f = Noisy(RampedZones(), 0.025, seed);
    const Eigen::VectorXd l = FuseAbsorption(f.local, f.variance, 50.0).absorption.array().log();
    EXPECT_LT(OptimalityViolation(l, f, 50.0), 1e-9) << seed;
  }
  common::GaussianNoise noise(11);
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Index n = 2 + trial % 29;
    NoisyField f{Eigen::VectorXd(n), Eigen::VectorXd(n)};
    const double spread = 0.01 + 0.1 * std::abs(noise.Next());
    for (Eigen::Index j = 0; j < n; ++j) {
      f.local[j] = std::exp(spread * noise.Next());
      f.variance[j] = std::pow(spread * f.local[j], 2) * std::exp(noise.Next());
    }
    const double lambda = std::exp(2.0 * noise.Next()) * 10.0;
    const Eigen::VectorXd l = FuseAbsorption(f.local, f.variance, lambda).absorption.array().log();
    EXPECT_LT(OptimalityViolation(l, f, lambda), 1e-9) << "trial " << trial;
  }
}

TEST(AbsorptionFusion, WithoutWeightTheCellsAreLeftAlone) {
  const NoisyField f = Noisy(RampedZones(), 0.025, 4);
  const FusedAbsorption fused = FuseAbsorption(f.local, f.variance, 0.0);
  EXPECT_EQ(fused.absorption, f.local);
  EXPECT_EQ(fused.variance, f.variance);
}

TEST(AbsorptionFusion, ScalesWithTheFieldAndStaysWithinItsRange) {
  // The prior is on ln eta: scaling every estimate (and its std) scales the result.
  const NoisyField f = Noisy(RampedZones(), 0.03, 5);
  const FusedAbsorption base = FuseAbsorption(f.local, f.variance, 50.0);
  const FusedAbsorption scaled = FuseAbsorption(2.5 * f.local, 6.25 * f.variance, 50.0);
  for (Eigen::Index j = 0; j < f.local.size(); ++j) {
    EXPECT_NEAR(scaled.absorption[j], 2.5 * base.absorption[j], 1e-9 * base.absorption[j]);
    EXPECT_NEAR(scaled.variance[j], 6.25 * base.variance[j], 1e-9 * base.variance[j]);
  }
  EXPECT_GE(base.absorption.minCoeff(), f.local.minCoeff() - 1e-12);
  EXPECT_LE(base.absorption.maxCoeff(), f.local.maxCoeff() + 1e-12);
}

TEST(AbsorptionFusion, CutsTheErrorOnRampedZonesAndReportsItsVariance) {
  // 2.5 % local noise, as the per-cell filters have on scenario 3; 40 panels.
  const Eigen::VectorXd truth = RampedZones();
  double local_sq = 0.0, fused_sq = 0.0, normalised_sq = 0.0, worst_ramp = 0.0;
  int cells = 0;
  for (std::uint64_t seed = 10; seed < 50; ++seed) {
    const NoisyField f = Noisy(truth, 0.025, seed);
    const FusedAbsorption fused = FuseAbsorption(f.local, f.variance, 50.0);
    for (Eigen::Index j = 0; j < truth.size(); ++j) {
      const double err = fused.absorption[j] - truth[j];
      local_sq += std::pow(f.local[j] / truth[j] - 1.0, 2);
      fused_sq += std::pow(err / truth[j], 2);
      normalised_sq += err * err / fused.variance[j];
      ++cells;
    }
    for (const Eigen::Index j : {20, 21, 42, 43, 60, 61, 82, 83}) {
      worst_ramp = std::max(worst_ramp, std::abs(fused.absorption[j] / truth[j] - 1.0));
    }
  }
  const double local_rms = std::sqrt(local_sq / cells), fused_rms = std::sqrt(fused_sq / cells);
  const double nees = normalised_sq / cells;
  std::printf("relative RMS error: local %.4f, fused %.4f; NEES %.2f; worst ramp cell %.4f\n",
              local_rms, fused_rms, nees, worst_ramp);
  EXPECT_NEAR(local_rms, 0.025, 0.002);   // the noise is what it says
  EXPECT_LT(fused_rms, 0.6 * local_rms);  // measured 0.0131 against 0.0250
  // The reported variance is the posterior's to within a factor of two (Laplace approximation at
  // the IRLS weights; the TV prior makes the posterior non-Gaussian at the edges).
  EXPECT_GT(nees, 0.5);
  EXPECT_LT(nees, 2.0);
  // Ramps are kept: a ramp cell ends no further off than ~4 local standard deviations.
  EXPECT_LT(worst_ramp, 0.1);
}

}  // namespace
}  // namespace curesim::estimation
