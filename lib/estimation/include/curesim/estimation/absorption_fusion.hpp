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
//
// On a panel (`FuseAbsorptionOnGrid`) the prior sums over the edges of the 4-neighbour grid graph
// among the cells fused, the rows' edges (along x) and the columns' (across):
//
//   J(l) = sum_j w_j (l_j - y_j)^2 / 2 + lambda (TV_rows(l) + TV_columns(l)),
//   y_j = ln eta^_j,  w_j = 1 / V_j,
//
// which the 1-D dynamic programme does not minimise. It is minimised by ADMM splitting the rows'
// prior from the columns': with the data shared half and half, f(u) = sum_j w_j (u_j - y_j)^2 / 4 +
// lambda TV_rows(u), g(v) the same with TV_columns, and the constraint u = v in the metric
// rho W (W = diag(w)), an iteration is
//
//   u <- argmin f(u) + rho/2 |u - v + z|_W^2     (a 1-D problem per row: the exact DP)
//   r <- alpha u + (1 - alpha) v                  (over-relaxation, alpha = 1.6)
//   v <- argmin g(v) + rho/2 |r - v + z|_W^2     (one per column)
//   z <- z + r - v,
//
// each a 1-D fused lasso of weights w_j (1/2 + rho) and data (y_j / 2 + rho c_j) / (1/2 + rho)
// (rho = 4, alpha = 1.6: on the shipped panels 8-11 iterations per frame from the previous
// frame's iterate, at most 62; on the uneven one 16 at alpha = 1, 19-29 at rho = 1, 2, 8, 16).
// It stops when max_j |u_j - v_j| and max_j |v_j - v_j(previous iteration)| are both at most
// `tolerance` (in ln eta), or after `max_iterations`, and returns (u + v) / 2. It can start from a
// previous call's iterate (v, z), which on a camera's next frame is nearly the answer.
//
// The variance on a panel is that of the same Gaussian majoriser restricted to the cross of the
// cell's row and column chains: a tree, on which the cell's precision is the row chain's plus the
// column chain's less its own data's, 1 / var_j = 1 / var_row_j + 1 / var_column_j - w_j (each
// from the chain's tridiagonal inverse). Dropping the other edges only removes information, so
// it bounds the majoriser's own variance from above; it is that variance exactly on a cell with
// neighbours in one direction only (a one-row grid is the 1-D fusion).

#include <Eigen/Dense>
#include <vector>

namespace curesim::estimation {

struct FusedAbsorption {
  Eigen::VectorXd absorption;  // eta, the posterior maximum
  Eigen::VectorXd variance;    // its approximate posterior variance
};

// In ln eta: differences of the minimiser below it (a flat segment's are exactly 0) weigh as if
// they were this large in the majoriser, which bounds the coupling of the cells of a segment.
inline constexpr double kFlatCorner = 1.0e-3;

// `local` and `local_variance` are the cells' own posteriors (eta > 0, variance > 0); lambda >= 0
// (0 returns the input unchanged). By reference, so that a segment is not copied.
FusedAbsorption FuseAbsorption(Eigen::Ref<const Eigen::VectorXd> local,
                               Eigen::Ref<const Eigen::VectorXd> local_variance, double lambda);

// The cells of a panel, `columns` along x by `rows` across, row by row (index i columns + j), and
// which of them are fused (`member`, one flag per cell); the others are left as they are.
struct FusionGrid {
  Eigen::Index columns = 0;
  Eigen::Index rows = 0;
  std::vector<bool> member;
};

struct GridFusionOptions {
  double tolerance = 1.0e-4;  // on the residuals, in ln eta
  int max_iterations = 200;
  double penalty = 4.0;     // rho
  double relaxation = 1.6;  // alpha, in (0, 2); 1: plain ADMM
};

// ADMM's iterate (v, z) per cell, NaN where the cell was not fused; what a later call starts from.
struct GridFusionIterate {
  Eigen::VectorXd log_absorption;  // v
  Eigen::VectorXd dual;            // z
};

enum class GridFusionStatus {
  kExact,           // no cell has neighbours both along and across: the 1-D DP, row or column
  kConverged,       // ADMM within the tolerance
  kIterationLimit,  // ADMM stopped at max_iterations; the last iterate is returned
};

struct GridFusion {
  FusedAbsorption fused;
  GridFusionIterate iterate;
  GridFusionStatus status = GridFusionStatus::kExact;
  int iterations = 0;
  double residual = 0.0;  // the larger of the two residuals at the end
};

// `local`, `local_variance` over every cell of `grid` (eta > 0, variance > 0); lambda >= 0.
// `start`, when given and of the grid's size, is the iterate to start from (cells whose v is NaN
// start from their own estimate, with z = 0).
GridFusion FuseAbsorptionOnGrid(const Eigen::VectorXd& local, const Eigen::VectorXd& local_variance,
                                const FusionGrid& grid, double lambda,
                                const GridFusionOptions& options = {},
                                const GridFusionIterate* start = nullptr);

// Diagonal of the inverse of the symmetric positive-definite tridiagonal matrix with diagonal
// `diagonal` and off-diagonal `off` (off[j] couples j and j+1), in O(N).
Eigen::VectorXd TridiagonalInverseDiagonal(const Eigen::VectorXd& diagonal,
                                           const Eigen::VectorXd& off);

}  // namespace curesim::estimation
