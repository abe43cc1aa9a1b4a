// Total-variation fusion of the per-cell absorption estimates (see the header).
#include "curesim/estimation/absorption_fusion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace curesim::estimation {

Eigen::VectorXd SolveTridiagonal(const Eigen::VectorXd& diagonal, const Eigen::VectorXd& off,
                                 const Eigen::VectorXd& rhs) {
  const Eigen::Index n = diagonal.size();
  Eigen::VectorXd pivot(n), x(n);
  pivot[0] = diagonal[0];
  x[0] = rhs[0];
  for (Eigen::Index j = 1; j < n; ++j) {
    const double factor = off[j - 1] / pivot[j - 1];
    pivot[j] = diagonal[j] - factor * off[j - 1];
    x[j] = rhs[j] - factor * x[j - 1];
  }
  x[n - 1] /= pivot[n - 1];
  for (Eigen::Index j = n - 2; j >= 0; --j) x[j] = (x[j] - off[j] * x[j + 1]) / pivot[j];
  return x;
}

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

FusedAbsorption FuseAbsorption(const Eigen::VectorXd& local, const Eigen::VectorXd& local_variance,
                               double lambda) {
  const Eigen::Index n = local.size();
  if (local_variance.size() != n || n == 0) {
    throw std::logic_error("absorption fusion: estimates and variances differ in size");
  }
  if (lambda <= 0.0 || n == 1) return {local, local_variance};

  const Eigen::VectorXd observed = local.array().log();
  const Eigen::VectorXd precision = local.array().square() / local_variance.array();
  const Eigen::VectorXd rhs = precision.cwiseProduct(observed);
  Eigen::VectorXd l = observed;
  Eigen::VectorXd diagonal(n), off(n - 1);
  for (int iteration = 0; iteration < kFusionIterations; ++iteration) {
    // Majoriser of Huber's |d| at the current differences: weight lambda / max(|d|, corner).
    diagonal = precision;
    for (Eigen::Index j = 0; j + 1 < n; ++j) {
      const double w = lambda / std::max(std::abs(l[j + 1] - l[j]), kHuberCorner);
      diagonal[j] += w;
      diagonal[j + 1] += w;
      off[j] = -w;
    }
    l = SolveTridiagonal(diagonal, off, rhs);
  }
  FusedAbsorption fused;
  fused.absorption = l.array().exp();
  fused.variance = TridiagonalInverseDiagonal(diagonal, off).cwiseProduct(
      fused.absorption.cwiseProduct(fused.absorption));
  return fused;
}

}  // namespace curesim::estimation
