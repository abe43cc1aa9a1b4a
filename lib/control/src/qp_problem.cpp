#include "curesim/control/qp_problem.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace curesim::control {

double QpProblem::Cost(const Eigen::VectorXd& z) const {
  return 0.5 * z.dot(hessian * z) + gradient.dot(z) + constant;
}

double QpProblem::MaxViolation(const Eigen::VectorXd& z) const {
  constexpr double kInfinite = std::numeric_limits<double>::infinity();
  double violation = 0.0;
  // Any NaN (in z or in the data) makes the point infinitely infeasible.
  for (Eigen::Index j = 0; j < z.size(); ++j) {
    const double below = lower(j) - z(j);
    const double above = z(j) - upper(j);
    if (std::isnan(below) || std::isnan(above)) return kInfinite;
    violation = std::max({violation, below, above});
  }
  if (num_inequalities() > 0) {
    const Eigen::VectorXd excess = inequality_matrix * z - inequality_bound;
    for (Eigen::Index r = 0; r < excess.size(); ++r) {
      if (std::isnan(excess(r))) return kInfinite;
      violation = std::max(violation, excess(r));
    }
  }
  return violation;
}

bool QpProblem::HasConsistentShape() const {
  const Eigen::Index n = gradient.size();
  const Eigen::Index m = inequality_bound.size();
  const bool rows_ok = m == 0 ? inequality_matrix.rows() == 0
                              : inequality_matrix.rows() == m && inequality_matrix.cols() == n;
  return hessian.rows() == n && hessian.cols() == n && lower.size() == n && upper.size() == n &&
         rows_ok;
}

}  // namespace curesim::control
