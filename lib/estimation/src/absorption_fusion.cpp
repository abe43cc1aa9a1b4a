// Total-variation fusion of the per-cell absorption estimates (see the header).
#include "curesim/estimation/absorption_fusion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace curesim::estimation {

Eigen::VectorXd TridiagonalInverseDiagonal(const Eigen::VectorXd& diagonal,
                                           const Eigen::VectorXd& off) {
  // Schur complements from either end: (A^-1)_jj = 1 / (forward_j + backward_j - a_j).
  const Eigen::Index n = diagonal.size();
  Eigen::VectorXd forward(n), backward(n);
  forward[0] = diagonal[0];
  for (Eigen::Index j = 1; j < n; ++j) {
    forward[j] = diagonal[j] - off[j - 1] * off[j - 1] / forward[j - 1];
  }
  backward[n - 1] = diagonal[n - 1];
  for (Eigen::Index j = n - 2; j >= 0; --j) {
    backward[j] = diagonal[j] - off[j] * off[j] / backward[j + 1];
  }
  return (forward + backward - diagonal).cwiseInverse();
}

namespace {

// One breakpoint of the piecewise-linear derivative F'(b) = a b + c of the forward pass: crossing
// `at` from left to right adds (slope, intercept) to (a, c).
struct Knot {
  double at, slope, intercept;
};

// The exact minimiser of sum_j w_j (l_j - y_j)^2 / 2 + lambda sum_j |l_(j+1) - l_j| by dynamic
// programming (Johnson, "A dynamic programming algorithm for the fused lasso", 2013), O(N).
// Forward: F_1(b) = w_1 (b - y_1)^2 / 2 and F_(j+1)(b) = w_(j+1) (b - y_(j+1))^2 / 2 +
// min_a [F_j(a) + lambda |b - a|], whose derivative is F_j' clamped to [-lambda, lambda]; the clamp
// points lo_j, hi_j are where F_j' = -lambda, +lambda. Backward: l_N minimises F_N and
// l_j = clamp(l_(j+1), lo_j, hi_j). F_j' is increasing with slopes >= w_j > 0, kept as its two
// tails and the knots between them, in a buffer that grows at both ends.
Eigen::VectorXd MinimiseTotalVariation(const Eigen::VectorXd& y, const Eigen::VectorXd& w,
                                       double lambda) {
  const Eigen::Index n = y.size();
  std::vector<Knot> knots(2 * static_cast<std::size_t>(n) + 2);
  std::size_t front = n + 1, back = n + 1;  // knots[front, back)
  Eigen::VectorXd lo(n), hi(n), l(n);
  double left_a = w[0], left_c = -w[0] * y[0], right_a = left_a, right_c = left_c;
  // Where F' = target, walking in from the left tail; the knots passed are dropped.
  auto cross_from_left = [&](double target, double& a, double& c) {
    a = left_a;
    c = left_c;
    while (front < back && a * knots[front].at + c <= target) {
      a += knots[front].slope;
      c += knots[front].intercept;
      ++front;
    }
    return (target - c) / a;
  };
  for (Eigen::Index j = 0; j + 1 < n; ++j) {
    double a = 0.0, c = 0.0;
    lo[j] = cross_from_left(-lambda, a, c);
    knots[--front] = {lo[j], a, c + lambda};
    left_a = 0.0;
    left_c = -lambda;
    a = right_a;
    c = right_c;
    while (front < back && a * knots[back - 1].at + c >= lambda) {
      --back;
      a -= knots[back].slope;
      c -= knots[back].intercept;
    }
    hi[j] = (lambda - c) / a;
    knots[back++] = {hi[j], -a, lambda - c};
    right_a = 0.0;
    right_c = lambda;
    // Add cell j+1's own term to every piece (the tails; knots hold differences).
    left_a += w[j + 1];
    left_c -= w[j + 1] * y[j + 1];
    right_a += w[j + 1];
    right_c -= w[j + 1] * y[j + 1];
  }
  double a = 0.0, c = 0.0;
  l[n - 1] = cross_from_left(0.0, a, c);
  for (Eigen::Index j = n - 2; j >= 0; --j) l[j] = std::clamp(l[j + 1], lo[j], hi[j]);
  return l;
}

}  // namespace

FusedAbsorption FuseAbsorption(const Eigen::VectorXd& local, const Eigen::VectorXd& local_variance,
                               double lambda) {
  const Eigen::Index n = local.size();
  if (local_variance.size() != n || n == 0) {
    throw std::logic_error("absorption fusion: estimates and variances differ in size");
  }
  if (lambda <= 0.0 || n == 1) return {local, local_variance};

  const Eigen::VectorXd precision = local.array().square() / local_variance.array();
  const Eigen::VectorXd l = MinimiseTotalVariation(local.array().log(), precision, lambda);

  // The variance: the inverse of precision + lambda D^T W D, W = diag(1 / max(|d_j|, corner)):
  // the Gaussian majoriser of the prior at the solution (the reweighted least-squares matrix).
  Eigen::VectorXd diagonal = precision, off(n - 1);
  for (Eigen::Index j = 0; j + 1 < n; ++j) {
    const double w = lambda / std::max(std::abs(l[j + 1] - l[j]), kFlatCorner);
    diagonal[j] += w;
    diagonal[j + 1] += w;
    off[j] = -w;
  }
  FusedAbsorption fused;
  fused.absorption = l.array().exp();
  fused.variance = TridiagonalInverseDiagonal(diagonal, off)
                       .cwiseProduct(fused.absorption.cwiseProduct(fused.absorption));
  return fused;
}

}  // namespace curesim::estimation
