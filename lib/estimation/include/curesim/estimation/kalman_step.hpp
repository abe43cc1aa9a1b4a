#pragma once
// The Kalman recursions the DEKF's state filter is made of, for a linear(ised) model
//   x(k+1) = A x(k) + w,  w ~ N(0, Q);     y(k) = H x(k) + v,  v ~ N(0, r),  H a row (1 x n).
//
//   time update:         P- = A P A^T + Q
//   measurement update:  s = H P- H^T + r,  K = P- H^T / s,
//                        P  = (I - K H) P- (I - K H)^T + K r K^T          (Joseph form)
//
// Joseph's form keeps P symmetric positive semi-definite in floating point, where the short form
// (I - K H) P- may not. On a time-invariant, detectable and stabilisable system K converges to the
// steady-state gain of the discrete algebraic Riccati equation (tested).

#include <Eigen/Dense>

namespace curesim::estimation {

template <int N>
using Vec = Eigen::Matrix<double, N, 1>;
template <int N>
using Mat = Eigen::Matrix<double, N, N>;

template <int N>
Mat<N> Symmetrised(const Mat<N>& p) {
  return 0.5 * (p + p.transpose());
}

// P- = A P A^T + Q.
template <int N>
Mat<N> PredictCovariance(const Mat<N>& p, const Mat<N>& a, const Mat<N>& q) {
  return Symmetrised<N>(a * p * a.transpose() + q);
}

// Gain of a scalar measurement y = H x + v with variance r, from the prior covariance.
template <int N>
Vec<N> ScalarGain(const Mat<N>& p_prior, const Eigen::Matrix<double, 1, N>& h, double r,
                  double* innovation_variance = nullptr) {
  const Vec<N> ph = p_prior * h.transpose();
  const double s = (h * ph)(0, 0) + r;
  if (innovation_variance != nullptr) *innovation_variance = s;
  return ph / s;
}

// Posterior covariance in Joseph form for gain `k`.
template <int N>
Mat<N> UpdateCovariance(const Mat<N>& p_prior, const Eigen::Matrix<double, 1, N>& h, double r,
                        const Vec<N>& k) {
  const Mat<N> i_kh = Mat<N>::Identity() - k * h;
  return Symmetrised<N>(i_kh * p_prior * i_kh.transpose() + r * k * k.transpose());
}

}  // namespace curesim::estimation
