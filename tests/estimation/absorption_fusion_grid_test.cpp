// The total-variation fusion of the cells' absorption on a panel's grid graph: against the 1-D DP
// on one row or column (bit for bit), against a slow exact solver (coordinate descent on the dual,
// to a duality gap of 1e-12) on small grids, and on a piecewise constant field of two zones.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "curesim/common/gaussian_noise.hpp"
#include "curesim/estimation/absorption_fusion.hpp"

namespace curesim::estimation {
namespace {

// A noisy field of local estimates and variances over a grid.
struct GridField {
  Eigen::VectorXd local, variance;
};
GridField NoisyGrid(const Eigen::VectorXd& truth, double spread, std::uint64_t seed) {
  common::GaussianNoise noise(seed);
  GridField f{truth, truth};
  for (Eigen::Index j = 0; j < truth.size(); ++j) {
    const double std_j = spread * std::exp(0.5 * noise.Next());
    f.local[j] = truth[j] * std::exp(std_j * noise.Next());
    f.variance[j] = std::pow(std_j * f.local[j], 2);
  }
  return f;
}

TEST(AbsorptionFusion2d, OneRowOrOneColumnGridIsTheOneDimensionalFusionBitForBit) {
  const Eigen::Index n = 140;
  Eigen::VectorXd truth(n);
  for (Eigen::Index j = 0; j < n; ++j) truth[j] = j < 50 ? 1.0 : (j < 90 ? 0.6 : 1.4);
  const GridField f = NoisyGrid(truth, 0.03, 7);
  for (const Eigen::Index passed : {Eigen::Index{2}, Eigen::Index{77}, n}) {
    const FusedAbsorption one = FuseAbsorption(f.local.head(passed), f.variance.head(passed), 50.0);
    std::vector<bool> member(n, false);
    std::fill(member.begin(), member.begin() + passed, true);
    for (const bool row : {true, false}) {
      const FusionGrid grid{row ? n : 1, row ? 1 : n, member};
      const GridFusion two = FuseAbsorptionOnGrid(f.local, f.variance, grid, 50.0);
      EXPECT_EQ(two.status, GridFusionStatus::kExact);
      for (Eigen::Index j = 0; j < n; ++j) {
        EXPECT_EQ(two.fused.absorption[j], j < passed ? one.absorption[j] : f.local[j]) << j;
        EXPECT_EQ(two.fused.variance[j], j < passed ? one.variance[j] : f.variance[j]) << j;
      }
    }
  }
}

// J(l) on the grid graph among the member cells.
double Objective(const Eigen::VectorXd& l, const Eigen::VectorXd& y, const Eigen::VectorXd& w,
                 const FusionGrid& g, double lambda) {
  double j_value = 0.0;
  for (Eigen::Index c = 0; c < l.size(); ++c) {
    if (!g.member[c]) continue;
    j_value += 0.5 * w[c] * (l[c] - y[c]) * (l[c] - y[c]);
    const Eigen::Index i = c / g.columns, k = c % g.columns;
    if (k + 1 < g.columns && g.member[c + 1]) j_value += lambda * std::abs(l[c + 1] - l[c]);
    if (i + 1 < g.rows && g.member[c + g.columns]) {
      j_value += lambda * std::abs(l[c + g.columns] - l[c]);
    }
  }
  return j_value;
}

// The slow exact solver: coordinate descent on the dual, min over s in [-1, 1]^E of
// sum_j (lambda (D^T s)_j)^2 / (2 w_j) - sum_j y_j lambda (D^T s)_j, l = y - lambda D^T s / w, run
// until the duality gap is below `gap` relative to the objective (the error in l is then at most
// sqrt(2 gap J / min w)).
Eigen::VectorXd DualReference(const Eigen::VectorXd& y, const Eigen::VectorXd& w,
                              const FusionGrid& g, double lambda, double gap) {
  std::vector<std::pair<Eigen::Index, Eigen::Index>> edges;  // (a, b): d = l_b - l_a
  for (Eigen::Index c = 0; c < y.size(); ++c) {
    if (!g.member[c]) continue;
    if (c % g.columns + 1 < g.columns && g.member[c + 1]) edges.emplace_back(c, c + 1);
    if (c / g.columns + 1 < g.rows && g.member[c + g.columns]) {
      edges.emplace_back(c, c + g.columns);
    }
  }
  std::vector<double> s(edges.size(), 0.0);
  Eigen::VectorXd l = y;  // l = y - lambda D^T s / w, D^T s = sum_e s_e (e_b - e_a)
  for (int sweep = 0; sweep < 200000; ++sweep) {
    for (std::size_t e = 0; e < edges.size(); ++e) {
      const auto [a, b] = edges[e];
      // The dual in s_e alone: with l_a, l_b linear in s_e, stationarity at l_b - l_a = 0.
      const double curvature = lambda * lambda * (1.0 / w[a] + 1.0 / w[b]);
      const double next = std::clamp(s[e] + lambda * (l[b] - l[a]) / curvature, -1.0, 1.0);
      const double change = next - s[e];
      l[b] -= lambda * change / w[b];
      l[a] += lambda * change / w[a];
      s[e] = next;
    }
    if (sweep % 100 != 99) continue;
    // Dual value: -(min of the Lagrangian) = J(l) minus the gap.
    double dual = 0.0;
    for (Eigen::Index c = 0; c < y.size(); ++c) {
      if (g.member[c]) dual += 0.5 * w[c] * (y[c] * y[c] - l[c] * l[c]);
    }
    const double primal = Objective(l, y, w, g, lambda);
    if (primal - dual < gap * (1.0 + primal)) return l;
  }
  ADD_FAILURE() << "the reference did not converge";
  return l;
}

TEST(AbsorptionFusion2d, MatchesASlowExactSolverOnSmallGrids) {
  common::GaussianNoise noise(3);
  for (int trial = 0; trial < 20; ++trial) {
    const FusionGrid base{5, 4, std::vector<bool>(20, true)};
    FusionGrid grid = base;
    // Some trials leave cells out (holes and a ragged edge).
    if (trial % 2 == 1) {
      grid.member[7] = grid.member[13] = grid.member[19] = false;
    }
    Eigen::VectorXd truth(20);
    for (Eigen::Index c = 0; c < 20; ++c) truth[c] = c % 5 < 2 ? 0.7 : 1.2;
    const GridField f = NoisyGrid(truth, 0.02 + 0.05 * std::abs(noise.Next()), 100 + trial);
    const double lambda = 5.0 * std::exp(1.5 * noise.Next());
    const GridFusionOptions tight{1e-10, 100000};
    const GridFusion fused = FuseAbsorptionOnGrid(f.local, f.variance, grid, lambda, tight);
    ASSERT_EQ(fused.status, GridFusionStatus::kConverged) << trial;
    Eigen::VectorXd y(20), w(20);
    for (Eigen::Index c = 0; c < 20; ++c) {
      y[c] = std::log(f.local[c]);
      w[c] = f.local[c] * f.local[c] / f.variance[c];
    }
    const Eigen::VectorXd reference = DualReference(y, w, grid, lambda, 1e-12);
    const double optimum = Objective(reference, y, w, grid, lambda);
    const Eigen::VectorXd l = fused.fused.absorption.array().log();
    for (Eigen::Index c = 0; c < 20; ++c) {
      if (!grid.member[c]) {
        EXPECT_EQ(fused.fused.absorption[c], f.local[c]);
        continue;
      }
      EXPECT_NEAR(l[c], reference[c], 1e-6) << "trial " << trial << " cell " << c;
    }
    EXPECT_LE(Objective(l, y, w, grid, lambda), optimum * (1.0 + 1e-9));
    // At the default tolerance (1e-4), from a cold start: within a few times that.
    const GridFusion loose = FuseAbsorptionOnGrid(f.local, f.variance, grid, lambda);
    EXPECT_EQ(loose.status, GridFusionStatus::kConverged);
    for (Eigen::Index c = 0; c < 20; ++c) {
      if (grid.member[c]) {
        EXPECT_NEAR(std::log(loose.fused.absorption[c]), reference[c], 5e-4);
      }
    }
  }
}

// Two zones (eta 0.6 on the left third, 1.3 elsewhere) under 3 % noise: each zone's cells come
// back within 2 % of their value (the cells at the edge carry TV's shrinkage), and a warm start
// from the iterate converges at once.
TEST(AbsorptionFusion2d, RecoversAPiecewiseConstantFieldOfTwoZones) {
  const Eigen::Index nx = 30, ny = 12, n = nx * ny;
  Eigen::VectorXd truth(n);
  for (Eigen::Index c = 0; c < n; ++c) truth[c] = c % nx < 10 ? 0.6 : 1.3;
  const GridField f = NoisyGrid(truth, 0.03, 21);
  const FusionGrid grid{nx, ny, std::vector<bool>(n, true)};
  const GridFusion fused = FuseAbsorptionOnGrid(f.local, f.variance, grid, 50.0);
  ASSERT_EQ(fused.status, GridFusionStatus::kConverged);
  double worst = 0.0, local_rms = 0.0, fused_rms = 0.0;
  for (Eigen::Index c = 0; c < n; ++c) {
    const double e = fused.fused.absorption[c] / truth[c] - 1.0;
    worst = std::max(worst, std::abs(e));
    fused_rms += e * e;
    local_rms += std::pow(f.local[c] / truth[c] - 1.0, 2);
    EXPECT_GT(fused.fused.variance[c], 0.0);
    EXPECT_LT(fused.fused.variance[c], f.variance[c]);
  }
  std::printf("[ fusion 2d ] %d iterations; worst %.4f, RMS %.4f against local RMS %.4f\n",
              fused.iterations, worst, std::sqrt(fused_rms / n), std::sqrt(local_rms / n));
  EXPECT_LT(worst, 0.02);
  EXPECT_LT(fused_rms, 0.1 * local_rms);
  const GridFusion again =
      FuseAbsorptionOnGrid(f.local, f.variance, grid, 50.0, {}, &fused.iterate);
  EXPECT_EQ(again.status, GridFusionStatus::kConverged);
  EXPECT_LE(again.iterations, 2);
  EXPECT_LT((again.fused.absorption - fused.fused.absorption).cwiseAbs().maxCoeff(), 5e-4);
}

}  // namespace
}  // namespace curesim::estimation
