// The plan's non-negative QP (Lawson-Hanson active set) against enumeration of all active sets.
#include "curesim/control/plan_nonnegative_qp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace curesim::control {
namespace {

// Exact minimiser of 0.5 v'Hv - f'v, v >= 0, by trying every free set (n <= 8).
Eigen::VectorXd Enumerate(const Eigen::MatrixXd& h, const Eigen::VectorXd& f) {
  const int n = static_cast<int>(f.size());
  Eigen::VectorXd best = Eigen::VectorXd::Zero(n);
  double best_cost = 0.0;
  for (int mask = 1; mask < (1 << n); ++mask) {
    std::vector<int> idx;
    for (int i = 0; i < n; ++i) {
      if (mask & (1 << i)) idx.push_back(i);
    }
    const int m = static_cast<int>(idx.size());
    Eigen::MatrixXd hp(m, m);
    Eigen::VectorXd fp(m);
    for (int a = 0; a < m; ++a) {
      fp(a) = f(idx[a]);
      for (int b = 0; b < m; ++b) hp(a, b) = h(idx[a], idx[b]);
    }
    const Eigen::VectorXd sp = hp.llt().solve(fp);
    if ((sp.array() < 0.0).any()) continue;
    Eigen::VectorXd v = Eigen::VectorXd::Zero(n);
    for (int a = 0; a < m; ++a) v(idx[a]) = sp(a);
    const double cost = 0.5 * v.dot(h * v) - f.dot(v);
    if (cost < best_cost) {
      best_cost = cost;
      best = v;
    }
  }
  return best;
}

TEST(PlanNonNegativeQp, MatchesEnumerationOfActiveSetsAndMeetsKkt) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  int with_bounds_active = 0;
  for (int trial = 0; trial < 80; ++trial) {
    const int n = 2 + trial % 7;
    Eigen::MatrixXd g(n + 3, n);
    for (Eigen::Index i = 0; i < g.size(); ++i) g.data()[i] = normal(rng);
    const Eigen::MatrixXd h = g.transpose() * g + 1e-3 * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd f(n);
    for (int i = 0; i < n; ++i) f(i) = normal(rng);
    const NonNegativeQpSolution s = SolveNonNegativeQp(h, f, Eigen::VectorXd());
    ASSERT_TRUE(s.converged) << trial;
    const Eigen::VectorXd exact = Enumerate(h, f);
    EXPECT_LE((s.v - exact).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + exact.norm())) << trial;
    // KKT: v >= 0, gradient >= 0, complementarity.
    const Eigen::VectorXd gradient = h * s.v - f;
    for (int i = 0; i < n; ++i) {
      EXPECT_GE(s.v(i), 0.0);
      EXPECT_GE(gradient(i), -1e-9);
      EXPECT_LE(std::abs(s.v(i) * gradient(i)), 1e-9);
    }
    with_bounds_active += (s.v.array() == 0.0).any() ? 1 : 0;
  }
  EXPECT_GE(with_bounds_active, 40);  // the bounds matter in most of the problems
}

TEST(PlanNonNegativeQp, UpdatedFactorMatchesEnumerationFromEveryStart) {
  // The free set's factor is updated as variables join and leave: from v = 0 (they join one by
  // one), from every variable free (most leave, some from the middle of the factor's order) and
  // from a random half, the minimiser is the same and exact.
  std::mt19937 rng(13);
  std::normal_distribution<double> normal;
  std::bernoulli_distribution half(0.5);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 3 + trial % 6;
    Eigen::MatrixXd g(n + 2, n);
    for (Eigen::Index i = 0; i < g.size(); ++i) g.data()[i] = normal(rng);
    const Eigen::MatrixXd h = g.transpose() * g + 1e-3 * Eigen::MatrixXd::Identity(n, n);
    Eigen::VectorXd f(n);
    for (int i = 0; i < n; ++i) f(i) = normal(rng);
    const Eigen::VectorXd exact = Enumerate(h, f);
    Eigen::VectorXd random_half(n);
    for (int i = 0; i < n; ++i) random_half(i) = half(rng) ? 1.0 : 0.0;
    for (const Eigen::VectorXd& start :
         {Eigen::VectorXd(), Eigen::VectorXd(Eigen::VectorXd::Ones(n)), random_half}) {
      const NonNegativeQpSolution s = SolveNonNegativeQp(h, f, start);
      ASSERT_TRUE(s.converged) << trial;
      EXPECT_LE((s.v - exact).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + exact.norm())) << trial;
    }
  }
}

TEST(PlanNonNegativeQp, WarmStartAtTheSolutionNeedsOneSolve) {
  Eigen::MatrixXd h(3, 3);
  h << 4, 1, 0, 1, 3, 1, 0, 1, 2;
  const Eigen::VectorXd f = Eigen::Vector3d(1.0, -2.0, 1.0);
  const NonNegativeQpSolution cold = SolveNonNegativeQp(h, f, Eigen::VectorXd());
  ASSERT_TRUE(cold.converged);
  EXPECT_EQ(cold.v(1), 0.0);
  const NonNegativeQpSolution warm = SolveNonNegativeQp(h, f, cold.v);
  EXPECT_TRUE(warm.converged);
  EXPECT_EQ(warm.iterations, 2);  // solve on the warm free set, then the optimality check
  EXPECT_GT(cold.iterations, warm.iterations);
  EXPECT_LE((warm.v - cold.v).norm(), 1e-14);
}

// The free set's factor as Add forms it, one bordered row at a time (row k: L_k,<k from the forward
// substitution of H_<k,k, the pivot H_kk - |L_k,<k|^2), then L y = f and L' x = y substituted, all
// by plain loops: the solution of an all-free problem.
Eigen::VectorXd SolveByBorderedRows(const Eigen::MatrixXd& h, const Eigen::VectorXd& f) {
  const Eigen::Index n = f.size();
  Eigen::MatrixXd l = Eigen::MatrixXd::Zero(n, n);
  const auto forward = [&l](Eigen::Index k, Eigen::VectorXd& x) {
    for (Eigen::Index i = 0; i < k; ++i) {
      x(i) /= l(i, i);
      for (Eigen::Index j = i + 1; j < k; ++j) x(j) -= l(j, i) * x(i);
    }
  };
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::VectorXd row = h.col(k).head(k);
    forward(k, row);
    l.row(k).head(k) = row.transpose();
    l(k, k) = std::sqrt(h(k, k) - row.squaredNorm());
  }
  Eigen::VectorXd x = f;
  forward(n, x);
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    double sum = x(i);
    for (Eigen::Index j = i + 1; j < n; ++j) sum -= l(j, i) * x(j);
    x(i) = sum / l(i, i);
  }
  return x;
}

// A warm start with every variable free factorises column by column over all rows, f's forward
// substitution among them: the same numbers as the bordered rows, bit for bit.
TEST(PlanNonNegativeQp, WarmStartOnEveryVariableEqualsTheBorderedFactorExactly) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  for (const int n : {1, 2, 3, 4, 5, 7, 8, 9, 16, 17, 31, 52}) {
    Eigen::MatrixXd g(n + 5, n);
    for (Eigen::Index i = 0; i < g.size(); ++i) g.data()[i] = normal(rng);
    Eigen::MatrixXd h = g.transpose() * g + Eigen::MatrixXd::Identity(n, n);
    h = h.selfadjointView<Eigen::Lower>();  // exactly symmetric
    const Eigen::VectorXd v = Eigen::VectorXd::Ones(n) + 0.5 * Eigen::VectorXd::Random(n);
    const Eigen::VectorXd f = h * v;
    const NonNegativeQpSolution s = SolveNonNegativeQp(h, f, Eigen::VectorXd::Ones(n));
    ASSERT_TRUE(s.converged) << n;
    ASSERT_TRUE((s.v.array() > 0.0).all()) << n;
    EXPECT_TRUE((s.v.array() == SolveByBorderedRows(h, f).array()).all()) << n;
  }
}

TEST(PlanNonNegativeQp, RejectsInconsistentSizes) {
  EXPECT_THROW(SolveNonNegativeQp(Eigen::MatrixXd::Identity(3, 3), Eigen::VectorXd::Ones(2),
                                  Eigen::VectorXd()),
               std::invalid_argument);
}

}  // namespace
}  // namespace curesim::control
