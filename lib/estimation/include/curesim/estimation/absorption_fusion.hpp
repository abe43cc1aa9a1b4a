#pragma once
// Spatial fusion of the per-cell absorption estimates (docs/estimator.md, section 4.1).
//
// Each cell's filter gives a Gaussian posterior of its own eta_j, N(eta^_j, P_j), from that cell's
// temperatures alone. The panel's absorption is piecewise smooth: neighbouring cells mostly share
// their value, and where they differ (a zone edge or a ramp) the change is monotone over a few
// cells. The fusion adds a total-variation prior on l_j = ln eta_j between neighbours,
//
//   p(l) ∝ exp(-lambda sum_j |l_(j+1) - l_j|),
//
// and returns, per cell, the maximum of the posterior
//
//   J(l) = sum_j (l_j - ln eta^_j)^2 / (2 V_j) + lambda sum_j |l_(j+1) - l_j|
//
// with V_j = P_j / eta^_j^2 (the local posterior, linearised in ln eta). A monotone ramp costs
// lambda times its total change however it is spread over the cells, so ramps are kept while
// cell-to-cell noise, which goes up and down, is flattened. J is minimised exactly, by dynamic
// programming in O(N) (no iterations).
//
// The variance returned is the diagonal of the inverse of the Gaussian majoriser of J at the
// minimiser: each |d| replaced by d^2 / (2 max(|d*|, kFlatCorner)) + const, the bound that touches
// it at the minimiser's difference d* (the matrix of reweighted least squares at its fixed point),
// so cells of one flat segment share their information and cells across a step hardly do. It is
// mapped back to eta: var(eta_j) = eta_j^2 var(l_j).

#include <Eigen/Dense>

namespace curesim::estimation {

struct FusedAbsorption {
  Eigen::VectorXd absorption;  // eta, the posterior maximum
  Eigen::VectorXd variance;    // its approximate posterior variance
};

// In ln eta: differences of the minimiser below it (a flat segment's are exactly 0) weigh as if
// they were this large in the majoriser, which bounds the coupling of the cells of a segment.
inline constexpr double kFlatCorner = 1.0e-3;

// `local` and `local_variance` are the cells' own posteriors (eta > 0, variance > 0); lambda >= 0
// (0 returns the input unchanged).
FusedAbsorption FuseAbsorption(const Eigen::VectorXd& local, const Eigen::VectorXd& local_variance,
                               double lambda);

// Diagonal of the inverse of the symmetric positive-definite tridiagonal matrix with diagonal
// `diagonal` and off-diagonal `off` (off[j] couples j and j+1), in O(N).
Eigen::VectorXd TridiagonalInverseDiagonal(const Eigen::VectorXd& diagonal,
                                           const Eigen::VectorXd& off);

}  // namespace curesim::estimation
