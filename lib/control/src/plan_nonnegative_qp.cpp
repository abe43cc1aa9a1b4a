// Lawson-Hanson active set for min 0.5 v'Hv - f'v, v >= 0 (see the header).
#include "curesim/control/plan_nonnegative_qp.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace curesim::control {
namespace {

// Minimiser of the QP restricted to the free set (the others held at 0).
Eigen::VectorXd SolveOnFreeSet(const Eigen::MatrixXd& h, const Eigen::VectorXd& f,
                               const std::vector<bool>& free) {
  const Eigen::Index n = f.size();
  std::vector<Eigen::Index> idx;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (free[static_cast<std::size_t>(i)]) idx.push_back(i);
  }
  Eigen::VectorXd s = Eigen::VectorXd::Zero(n);
  if (idx.empty()) return s;
  const auto m = static_cast<Eigen::Index>(idx.size());
  Eigen::MatrixXd hp(m, m);
  Eigen::VectorXd fp(m);
  for (Eigen::Index a = 0; a < m; ++a) {
    fp(a) = f(idx[static_cast<std::size_t>(a)]);
    for (Eigen::Index b = 0; b < m; ++b) {
      hp(a, b) = h(idx[static_cast<std::size_t>(a)], idx[static_cast<std::size_t>(b)]);
    }
  }
  const Eigen::VectorXd sp = hp.ldlt().solve(fp);
  for (Eigen::Index a = 0; a < m; ++a) s(idx[static_cast<std::size_t>(a)]) = sp(a);
  return s;
}

}  // namespace

NonNegativeQpSolution SolveNonNegativeQp(const Eigen::MatrixXd& h, const Eigen::VectorXd& f,
                                         const Eigen::VectorXd& warm_start, double tolerance,
                                         int max_iterations) {
  const Eigen::Index n = f.size();
  if (h.rows() != n || h.cols() != n) {
    throw std::invalid_argument("SolveNonNegativeQp: H must be n x n with n = f.size()");
  }
  NonNegativeQpSolution out;
  out.v = Eigen::VectorXd::Zero(n);
  if (n == 0) {
    out.converged = true;
    return out;
  }
  if (max_iterations <= 0) max_iterations = static_cast<int>(3 * n + 10);
  std::vector<bool> free(static_cast<std::size_t>(n), false);
  if (warm_start.size() == n) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double w = warm_start(i);
      if (std::isfinite(w) && w > 0.0) {
        out.v(i) = w;
        free[static_cast<std::size_t>(i)] = true;
      }
    }
  }
  const double scale = std::max(f.cwiseAbs().maxCoeff(), 1e-300);
  bool first = true;
  for (int outer = 0; outer < max_iterations; ++outer) {
    out.iterations = outer + 1;
    if (!first) {
      // Optimality on the variables at zero; else free the most negative gradient.
      const Eigen::VectorXd gradient = h * out.v - f;
      Eigen::Index best = -1;
      double most_negative = -tolerance * scale;
      for (Eigen::Index i = 0; i < n; ++i) {
        if (!free[static_cast<std::size_t>(i)] && gradient(i) < most_negative) {
          most_negative = gradient(i);
          best = i;
        }
      }
      if (best < 0) {
        out.converged = true;
        return out;
      }
      free[static_cast<std::size_t>(best)] = true;
    }
    first = false;
    // Inner loop: move towards the free-set minimiser, dropping variables that reach zero.
    for (Eigen::Index inner = 0; inner <= n; ++inner) {
      const Eigen::VectorXd s = SolveOnFreeSet(h, f, free);
      double alpha = 1.0;
      Eigen::Index blocking = -1;
      for (Eigen::Index i = 0; i < n; ++i) {
        if (!free[static_cast<std::size_t>(i)] || s(i) > 0.0) continue;
        const double denom = out.v(i) - s(i);
        const double a = denom > 0.0 ? out.v(i) / denom : 0.0;
        if (a < alpha) {
          alpha = a;
          blocking = i;
        }
      }
      if (blocking < 0) {
        out.v = s;
        break;
      }
      out.v += alpha * (s - out.v);
      for (Eigen::Index i = 0; i < n; ++i) {
        if (free[static_cast<std::size_t>(i)] && (i == blocking || out.v(i) <= 0.0)) {
          free[static_cast<std::size_t>(i)] = false;
          out.v(i) = 0.0;
        }
      }
    }
  }
  return out;
}

}  // namespace curesim::control
