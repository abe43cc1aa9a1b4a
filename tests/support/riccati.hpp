#pragma once
// Steady-state Kalman filter by the structured doubling algorithm (Chu, Fan, Lin, Wang 2004),
// independent of the Riccati recursion the filter itself runs. For
//   x(k+1) = A x(k) + w, w ~ N(0, Q);   y(k) = C x(k) + v, v ~ N(0, R),
// the prior covariance P solves the filtering DARE
//   P = A P A^T - A P C^T (C P C^T + R)^-1 C P A^T + Q,
// the control DARE of (A^T, C^T). SDA: A0 = A^T, G0 = C^T R^-1 C, H0 = Q,
//   W = I + G H,  A' = A W^-1 A,  G' = G + A W^-1 G A^T,  H' = H + A^T H W^-1 A,   H -> P,
// converging quadratically.
#include <Eigen/Dense>
#include <stdexcept>

namespace curesim::testing {

struct SteadyStateFilter {
  Eigen::MatrixXd prior_covariance;  // P
  Eigen::MatrixXd gain;              // K = P C^T (C P C^T + R)^-1
};

inline SteadyStateFilter SolveFilterDareByDoubling(const Eigen::MatrixXd& a,
                                                   const Eigen::MatrixXd& c,
                                                   const Eigen::MatrixXd& q,
                                                   const Eigen::MatrixXd& r) {
  const Eigen::Index n = a.rows();
  const Eigen::MatrixXd identity = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd ak = a.transpose();
  Eigen::MatrixXd gk = c.transpose() * r.inverse() * c;
  Eigen::MatrixXd hk = q;
  for (int it = 0; it < 100; ++it) {
    const Eigen::PartialPivLU<Eigen::MatrixXd> w(identity + gk * hk);
    const Eigen::MatrixXd w_a = w.solve(ak);
    const Eigen::MatrixXd w_g = w.solve(gk);
    const Eigen::MatrixXd h_next = hk + ak.transpose() * hk * w_a;
    const Eigen::MatrixXd g_next = gk + ak * w_g * ak.transpose();
    ak = ak * w_a;
    const double change = (h_next - hk).norm();
    hk = 0.5 * (h_next + h_next.transpose());
    gk = 0.5 * (g_next + g_next.transpose());
    if (change <= 1e-15 * hk.norm()) {
      SteadyStateFilter out;
      out.prior_covariance = hk;
      out.gain = hk * c.transpose() * (c * hk * c.transpose() + r).inverse();
      return out;
    }
  }
  throw std::runtime_error("SolveFilterDareByDoubling: no convergence");
}

}  // namespace curesim::testing
