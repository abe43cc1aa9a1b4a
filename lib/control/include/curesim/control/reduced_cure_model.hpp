#pragma once
// The controller's reduced polymerisation model and its linearisation (paper Eqs. 14-20, corrected
// as model.md section 4 asks: the factor kappa dt_c is in B, and u scales with sqrt(eta)).
//
// One control step dt_c [s] of the normalised monomer m_j = M_j / M_init, forward Euler (Eq. 14):
//   m_j(i+1) = m_j(i) + kappa dt_c u_j(U(i)) m_j(i),     kappa < 0 [1/s per sqrt(einstein/(m^2
//   s))],
// with u_j(U) the triangular source of triangular_source.hpp. The cells decouple (no conduction in
// the kinetics) and the map is bilinear in (m, u).
//
// Linearisation about (m0, U0), first order in m - m0 and U - U0 (Eqs. 15-20):
//   m(i+1) ~= A m(i) + B (U(i) - U0),
//   A   = diag(1 + kappa dt_c u_j(U0))                                    (N x N, diagonal)
//   B_j = kappa dt_c m0_j [du_j/du_m, du_j/dx_a](U0)                      (N x 2)
//       = kappa dt_c m0_j g_j [tri(s_j), u_m0 sign(s_j) / w],  s_j = x_j - x_a0,  0 if |s_j| >= w.
// There is no affine term: f(m0, U0) = A m0 because the map is linear in m. B is non-zero only in
// the footprint |x_j - x_a0| < w (about 2 w / dx = 31 cells of 140 at the defaults).
// Note that B's position column is proportional to u_m0: linearising at zero power removes the
// position channel (model.md section 4, pitfalls); the caller chooses U0 and may floor u_m0.

#include <Eigen/Dense>
#include <vector>

#include "curesim/control/triangular_source.hpp"

namespace curesim::control {

struct LinearCureModel {
  Eigen::VectorXd a;                    // diagonal of A (N)
  Eigen::MatrixXd b;                    // B (N x 2), columns (u_m, x_a)
  SourceInput input_point;              // U0
  std::vector<Eigen::Index> footprint;  // rows of B that may be non-zero, ascending
};

class ReducedCureModel {
 public:
  // Throws std::invalid_argument unless kappa and dt_c are finite and dt_c > 0.
  ReducedCureModel(TriangularSource source, double kappa, double control_period_s);

  // m(i+1) from m(i) and U(i); `gain` is g = sqrt(eta) beta (N).
  Eigen::VectorXd Step(const Eigen::VectorXd& monomer, const Eigen::VectorXd& gain,
                       const SourceInput& input) const;

  // A and B about (m0, U0) = (`monomer`, `input_point`), U0 finite; `gain` is read on the
  // footprint only (elsewhere A_j = 1 and B_j = 0 whatever g_j).
  LinearCureModel Linearise(const Eigen::VectorXd& monomer, const Eigen::VectorXd& gain,
                            const SourceInput& input_point) const;

  const TriangularSource& source() const { return source_; }
  double kappa() const { return kappa_; }
  double control_period_s() const { return control_period_s_; }

 private:
  TriangularSource source_;
  double kappa_;
  double control_period_s_;
};

}  // namespace curesim::control
