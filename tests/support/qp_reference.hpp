#pragma once
// Test support for the QP solver: an exact reference solution by active-set enumeration, an exact
// non-negative least-squares solver, a KKT check and random test problems. Header-only, small
// problems only (exponential in the number of constraints), independent of NLopt.
//
// All constraints of a control::QpProblem are written as rows a_k' z <= b_k: the finite upper bounds
// (e_j' z <= ub_j), the finite lower bounds (-e_j' z <= -lb_j) and the rows of C z <= d with finite d.
// For a strictly convex QP the minimiser z* is the unique point with multipliers lambda >= 0 such that
//   H z* + g + sum_k lambda_k a_k = 0                  (stationarity)
//   a_k' z* <= b_k                                      (primal feasibility)
//   lambda_k (b_k - a_k' z*) = 0                        (complementary slackness).
// Enumerating working sets W (|W| <= n, rows linearly independent) and solving the equality-
// constrained KKT system [H A_W'; A_W 0] [z; lambda_W] = [-g; b_W] finds it exactly: the first W
// whose solution is feasible with lambda_W >= 0 gives z*.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "curesim/control/qp_problem.hpp"

namespace curesim::testing {

struct Inequalities {
  Eigen::MatrixXd a;  // rows a_k'
  Eigen::VectorXd b;
};

inline Inequalities AllInequalities(const control::QpProblem& q) {
  const Eigen::Index n = q.num_variables();
  std::vector<Eigen::VectorXd> rows;
  std::vector<double> bounds;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (std::isfinite(q.upper(j))) {
      rows.push_back(Eigen::VectorXd::Unit(n, j));
      bounds.push_back(q.upper(j));
    }
    if (std::isfinite(q.lower(j))) {
      rows.push_back(-Eigen::VectorXd::Unit(n, j));
      bounds.push_back(-q.lower(j));
    }
  }
  for (Eigen::Index r = 0; r < q.num_inequalities(); ++r) {
    if (!std::isfinite(q.inequality_bound(r))) continue;
    rows.push_back(q.inequality_matrix.row(r).transpose());
    bounds.push_back(q.inequality_bound(r));
  }
  Inequalities all;
  all.a.resize(static_cast<Eigen::Index>(rows.size()), n);
  all.b.resize(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    all.a.row(static_cast<Eigen::Index>(k)) = rows[k].transpose();
    all.b(static_cast<Eigen::Index>(k)) = bounds[k];
  }
  return all;
}

// Calls visit(subset) for every subset of {0..m-1} of size <= max_size, by increasing size, each in
// lexicographic order; stops early when visit returns true.
template <typename Visit>
bool ForEachSubset(int m, int max_size, Visit&& visit) {
  std::vector<int> subset;
  for (int size = 0; size <= max_size && size <= m; ++size) {
    subset.resize(static_cast<std::size_t>(size));
    for (int i = 0; i < size; ++i) subset[static_cast<std::size_t>(i)] = i;
    while (true) {
      if (visit(subset)) return true;
      int i = size - 1;
      while (i >= 0 && subset[static_cast<std::size_t>(i)] == m - size + i) --i;
      if (i < 0) break;
      ++subset[static_cast<std::size_t>(i)];
      for (int k = i + 1; k < size; ++k) {
        subset[static_cast<std::size_t>(k)] = subset[static_cast<std::size_t>(k - 1)] + 1;
      }
    }
  }
  return false;
}

struct ReferenceSolution {
  bool found = false;
  Eigen::VectorXd z;
  Eigen::VectorXd multipliers;  // one per row of AllInequalities(q)
  std::vector<int> active;      // the working set that produced z
};

// Number of subsets of {0..m-1} of size <= k (saturates at `limit`).
inline double CountSubsets(int m, int k, double limit) {
  double total = 0.0, term = 1.0;  // term = C(m, size)
  for (int size = 0; size <= k && size <= m; ++size) {
    total += term;
    if (total >= limit) return limit;
    term = term * (m - size) / (size + 1);
  }
  return total;
}

// Exact minimiser of a strictly convex QP by enumerating working sets. `tolerance` is the slack
// allowed on feasibility and on the sign of the multipliers (round-off of the KKT solves). Refuses
// (found = false) when there are more than `max_working_sets` working sets to try.
inline ReferenceSolution SolveByEnumeration(const control::QpProblem& q,
                                            double tolerance = 1e-10,
                                            double max_working_sets = 1e6) {
  const Inequalities all = AllInequalities(q);
  const Eigen::Index n = q.num_variables();
  const auto m = static_cast<int>(all.b.size());
  ReferenceSolution best;
  if (CountSubsets(m, static_cast<int>(n), max_working_sets) >= max_working_sets) return best;
  ForEachSubset(m, static_cast<int>(n), [&](const std::vector<int>& w) {
    const auto k = static_cast<Eigen::Index>(w.size());
    Eigen::MatrixXd a_w(k, n);
    Eigen::VectorXd b_w(k);
    for (Eigen::Index r = 0; r < k; ++r) {
      a_w.row(r) = all.a.row(w[static_cast<std::size_t>(r)]);
      b_w(r) = all.b(w[static_cast<std::size_t>(r)]);
    }
    if (k > 0 && Eigen::FullPivLU<Eigen::MatrixXd>(a_w).rank() < k) return false;
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + k, n + k);
    kkt.topLeftCorner(n, n) = q.hessian;
    kkt.topRightCorner(n, k) = a_w.transpose();
    kkt.bottomLeftCorner(k, n) = a_w;
    Eigen::VectorXd rhs(n + k);
    rhs << -q.gradient, b_w;
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(kkt);
    if (!lu.isInvertible()) return false;
    const Eigen::VectorXd solution = lu.solve(rhs);
    const Eigen::VectorXd z = solution.head(n);
    const Eigen::VectorXd lambda = solution.tail(k);
    if (k > 0 && lambda.minCoeff() < -tolerance) return false;
    const Eigen::VectorXd slack = all.b - all.a * z;
    for (Eigen::Index r = 0; r < slack.size(); ++r) {
      if (slack(r) < -tolerance * (1.0 + std::abs(all.b(r)))) return false;
    }
    best.found = true;
    best.z = z;
    best.multipliers = Eigen::VectorXd::Zero(m);
    for (Eigen::Index r = 0; r < k; ++r) best.multipliers(w[static_cast<std::size_t>(r)]) = lambda(r);
    best.active = w;
    return true;
  });
  return best;
}

// argmin_{x >= 0} ||M x - v||, exactly, by enumerating supports (some minimiser has linearly
// independent support columns, on which it is the unconstrained least-squares solution).
inline Eigen::VectorXd NonNegativeLeastSquares(const Eigen::MatrixXd& m, const Eigen::VectorXd& v) {
  const auto k = static_cast<int>(m.cols());
  Eigen::VectorXd best = Eigen::VectorXd::Zero(k);
  double best_residual = v.norm();
  ForEachSubset(k, std::min<int>(k, static_cast<int>(m.rows())), [&](const std::vector<int>& s) {
    if (s.empty()) return false;
    Eigen::MatrixXd m_s(m.rows(), static_cast<Eigen::Index>(s.size()));
    for (std::size_t c = 0; c < s.size(); ++c) m_s.col(static_cast<Eigen::Index>(c)) = m.col(s[c]);
    const Eigen::VectorXd x_s = m_s.colPivHouseholderQr().solve(v);
    if (x_s.minCoeff() < 0.0) return false;
    const double residual = (m_s * x_s - v).norm();
    if (residual < best_residual) {
      best_residual = residual;
      best.setZero();
      for (std::size_t c = 0; c < s.size(); ++c) best(s[c]) = x_s(static_cast<Eigen::Index>(c));
    }
    return false;
  });
  return best;
}

struct KktReport {
  double stationarity = 0.0;       // ||H z + g + A_act' lambda||_inf with lambda from NNLS
  double primal_violation = 0.0;   // max_k (a_k' z - b_k)^+
  double complementarity = 0.0;    // max_k lambda_k |b_k - a_k' z|
  int active = 0;                  // constraints with slack <= active_tolerance
};

// Checks the KKT conditions at `z`: the constraints within `active_tolerance` of equality are taken
// as active, and their multipliers are recovered by non-negative least squares on stationarity.
inline KktReport CheckKkt(const control::QpProblem& q, const Eigen::VectorXd& z,
                          double active_tolerance) {
  const Inequalities all = AllInequalities(q);
  const Eigen::VectorXd slack = all.b - all.a * z;
  std::vector<Eigen::Index> active;
  KktReport report;
  for (Eigen::Index r = 0; r < slack.size(); ++r) {
    report.primal_violation = std::max(report.primal_violation, -slack(r));
    if (slack(r) <= active_tolerance) active.push_back(r);
  }
  report.active = static_cast<int>(active.size());
  const Eigen::VectorXd residual = q.hessian * z + q.gradient;
  Eigen::MatrixXd normals(z.size(), static_cast<Eigen::Index>(active.size()));
  for (std::size_t c = 0; c < active.size(); ++c) {
    normals.col(static_cast<Eigen::Index>(c)) = all.a.row(active[c]).transpose();
  }
  const Eigen::VectorXd lambda = NonNegativeLeastSquares(normals, -residual);
  report.stationarity = (residual + normals * lambda).lpNorm<Eigen::Infinity>();
  for (std::size_t c = 0; c < active.size(); ++c) {
    report.complementarity = std::max(
        report.complementarity, lambda(static_cast<Eigen::Index>(c)) * std::abs(slack(active[c])));
  }
  return report;
}

// Reproducible random numbers (the standard distributions are implementation-defined).
class TestRandom {
 public:
  explicit TestRandom(std::uint64_t seed) : engine_(seed) {}
  double Uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(engine_() >> 11) * 0x1.0p-53;
  }
  double Normal() {  // Box-Muller
    const double u1 = 1.0 - Uniform(0.0, 1.0);
    const double u2 = Uniform(0.0, 1.0);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }
  Eigen::VectorXd Uniform(Eigen::Index n, double lo, double hi) {
    Eigen::VectorXd v(n);
    for (Eigen::Index i = 0; i < n; ++i) v(i) = Uniform(lo, hi);
    return v;
  }
  Eigen::MatrixXd Normal(Eigen::Index rows, Eigen::Index cols) {
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index j = 0; j < cols; ++j) {
      for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = Normal();
    }
    return m;
  }

 private:
  std::mt19937_64 engine_;
};

// A strictly convex QP in n variables with a box around 0 and `rows` general inequalities that 0
// satisfies strictly, so it is feasible; the unconstrained minimiser usually lies outside, which
// makes some constraints active.
inline control::QpProblem RandomStrictlyConvexQp(TestRandom& random, Eigen::Index n,
                                                 Eigen::Index rows) {
  control::QpProblem q;
  const Eigen::MatrixXd m = random.Normal(n, n);
  q.hessian = m * m.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  q.gradient = 2.0 * random.Normal(n, 1);
  q.constant = random.Uniform(-1.0, 1.0);
  q.lower = -random.Uniform(n, 0.2, 1.0);
  q.upper = random.Uniform(n, 0.2, 1.0);
  q.inequality_matrix = random.Normal(rows, n);
  q.inequality_bound = random.Uniform(rows, 0.05, 0.5);
  return q;
}

}  // namespace curesim::testing
