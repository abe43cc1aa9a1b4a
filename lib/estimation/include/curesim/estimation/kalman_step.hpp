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

// The same for A = [[a00, a01, 0], [0, 1, 0], [a20, a21, a22]], the DEKF cell model's pattern
// (dekf_cell_model.hpp): the products without the terms of A's fixed zeros and ones, the other
// sums in the association of Eigen's 3 x 3 products, a0 + (a1 + a2). Value for value the general
// form's (tested).
inline Mat<3> PredictCellCovariance(const Mat<3>& p, const Mat<3>& a, const Mat<3>& q) {
  Mat<3> ap;
  for (int j = 0; j < 3; ++j) {
    ap(0, j) = a(0, 0) * p(0, j) + a(0, 1) * p(1, j);
    ap(1, j) = p(1, j);
    ap(2, j) = a(2, 0) * p(0, j) + (a(2, 1) * p(1, j) + a(2, 2) * p(2, j));
  }
  Mat<3> apat_q;
  for (int i = 0; i < 3; ++i) {
    apat_q(i, 0) = (ap(i, 0) * a(0, 0) + ap(i, 1) * a(0, 1)) + q(i, 0);
    apat_q(i, 1) = ap(i, 1) + q(i, 1);
    apat_q(i, 2) = (ap(i, 0) * a(2, 0) + (ap(i, 1) * a(2, 1) + ap(i, 2) * a(2, 2))) + q(i, 2);
  }
  return Symmetrised<3>(apat_q);
}

// A V for the same pattern of A and V of C columns (the DEKF's psi, 3 x 1, and Phi's state rows,
// 3 x 2): row 0 a00 v0 + a01 v1, row 1 v1, row 2 in the association of Eigen's 3 x 3 products,
// a20 v0 + (a21 v1 + a22 v2). The terms left out are A's fixed zeros and ones times V: a product
// 0 v is a zero and 1 v is v, and adding a zero to a sum changes at most the sign of a zero
// result, which no later step (sums, products, comparisons) can turn into a nonzero difference.
// Value for value the general product's (tested).
template <int C>
Eigen::Matrix<double, 3, C> ApplyCellJacobian(const Mat<3>& a,
                                              const Eigen::Matrix<double, 3, C>& v) {
  Eigen::Matrix<double, 3, C> out;
  for (int j = 0; j < C; ++j) {
    out(0, j) = a(0, 0) * v(0, j) + a(0, 1) * v(1, j);
    out(1, j) = v(1, j);
    out(2, j) = a(2, 0) * v(0, j) + (a(2, 1) * v(1, j) + a(2, 2) * v(2, j));
  }
  return out;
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

// The same two for H = e_i^T, coordinate i measured (the DEKF's camera reads T): the products
// without their zero terms. Every row of I - K H has at most two nonzero entries, so each sum
// above has at most two nonzero terms, whose order cannot change the result: these equal the
// general form's value for value (tested), at a fraction of the work. Inlined where called, so
// that the gain stays in registers (through memory, the 3-vectors' mixed scalar stores and
// packet loads stall on store forwarding).
template <int N>
[[gnu::always_inline]] inline Vec<N> CoordinateGain(const Mat<N>& p_prior, int i, double r,
                                                    double* innovation_variance = nullptr) {
  const double s = p_prior(i, i) + r;
  if (innovation_variance != nullptr) *innovation_variance = s;
  // Entry by entry: the time update has just stored the column by scalars, and a packet load of
  // it stalled on store forwarding.
  Vec<N> k;
  for (int a = 0; a < N; ++a) k[a] = p_prior(a, i) / s;
  return k;
}

template <int N>
[[gnu::always_inline]] inline Mat<N> UpdateCovarianceOfCoordinate(const Mat<N>& p_prior, int i,
                                                                  double r, const Vec<N>& k) {
  // M = (I - K e_i^T) P-: row a is P-_a - K_a P-_i, row i (1 - K_i) P-_i.
  const double keep = 1.0 - k[i];
  Mat<N> m;
  for (int a = 0; a < N; ++a) m.row(a) = p_prior.row(a) - k[a] * p_prior.row(i);
  m.row(i) = keep * p_prior.row(i);
  // Z = M (I - K e_i^T)^T + r K K^T: column b of the first is M_b - K_b M_i, column i
  // (1 - K_i) M_i; the result is (Z + Z^T) / 2.
  Mat<N> z;
  for (int b = 0; b < N; ++b) {
    for (int a = 0; a < N; ++a) {
      z(a, b) = (b == i ? m(a, i) * keep : m(a, b) - m(a, i) * k[b]) + (r * k[a]) * k[b];
    }
  }
  Mat<N> out;
  for (int b = 0; b < N; ++b) {
    for (int a = 0; a < N; ++a) out(a, b) = 0.5 * (z(a, b) + z(b, a));
  }
  return out;
}

}  // namespace curesim::estimation
