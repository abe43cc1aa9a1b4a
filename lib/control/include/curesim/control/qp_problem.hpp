#pragma once
// A dense, small, convex quadratic programme (the MPC's QP, paper Eqs. 28-29):
//
//   minimise    0.5 z' H z + g' z + c
//   subject to  lb <= z <= ub            (entries may be -inf / +inf)
//               C z <= d                 (rows of d may be +inf: no constraint)
//
// H must be symmetric (the gradient is taken as H z + g) and positive semi-definite; the solver
// assumes convexity but only reports, never checks, what happens without it.

#include <Eigen/Dense>

namespace curesim::control {

struct QpProblem {
  Eigen::MatrixXd hessian;            // H (n x n)
  Eigen::VectorXd gradient;           // g (n)
  double constant = 0.0;              // c, added to the reported cost only
  Eigen::VectorXd lower;              // lb (n)
  Eigen::VectorXd upper;              // ub (n)
  Eigen::MatrixXd inequality_matrix;  // C (m x n), m may be 0
  Eigen::VectorXd inequality_bound;   // d (m)

  Eigen::Index num_variables() const { return gradient.size(); }
  Eigen::Index num_inequalities() const { return inequality_bound.size(); }

  // 0.5 z' H z + g' z + c.
  double Cost(const Eigen::VectorXd& z) const;
  // The largest violation max(0, lb - z, z - ub, C z - d) over all bounds and rows.
  double MaxViolation(const Eigen::VectorXd& z) const;
  // True when every dimension agrees with n = gradient.size().
  bool HasConsistentShape() const;
};

}  // namespace curesim::control
