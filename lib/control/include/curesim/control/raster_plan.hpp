#pragma once
// The whole-scan plan of a panel scanned on a raster path (docs/mpc.md section 12): the 1-D plan
// of scan_plan.hpp on every remaining pass, fitted together so that each cell's dose from all
// passes (past ones are already in the estimate's monomer) reaches the set point.
//
// Pass-local coordinate. Pass p runs along x at y_p, forward on even passes and back on odd ones;
// its local coordinate is xi = x (forward) or x_start + x_end - x (back), so that every pass runs
// from xi = x_start to xi = x_end, as a strip's scan does.
//
// Exposure. A source of amplitude u_m at (x_a, y_p) gives cell (x_j, y_j) the root irradiance
// sqrt(eta_j) u_m K, K = d0^2 / ((x_j - x_a)^2 + c_j^2), c_j^2 = (y_j - y_p)^2 + d0^2. Per pass q
// the plan has, as the strip's, a start dwell w_0q at xi = x_start (on the current pass only while
// the source is there), densities rho_qs >= 0 [amplitude s / m] on the segments [b_s, b_s+1] of the
// node grid (the current pass's first one cut at the source's xi) and an end dwell w_Eq at
// xi = x_end of at least the ramp-down exposure from the arrival amplitude. The plan's effective
// exposure of cell j is linear in them:
//   P_j = sqrt(eta_j) sum_q [ beta K_q(xi_j - x_start) w_0q + sum_s beta rho_qs Kint_qs(xi_j)
//                             + beta K_q(xi_j - x_end) w_Eq ],
//   Kint_qs(xi) = integral_{b_s}^{b_s+1} K_q dy
//               = (d0^2 / c) [atan((b_s+1 - xi) / c) - atan((b_s - xi) / c)],
// with xi_j the cell's local coordinate on pass q and c its c on pass q. The bleaching factors
// beta = exp(-a D) are evaluated at the dose the cell has reached, in time order, along the
// previous plan, with the dose of a segment eta u rho integral K_q^2 (SquareIntegral) and
// u = min(u_max, rho v_max), as on a strip.
//
// Fit: non-negative least squares on the fitted cells, x in [x_start, x_end] and y between the
// first and the last pass, every `column_stride`-th column and `row_stride`-th row, against their
// needs,
//   minimise sum_j (P_j - N_j)^2 + sum_q lambda_q sum_s (rho_qs - rho_qs+1)^2,
// lambda_q = smoothing * mean_s (G'G)_ss over pass q's segments; within pi d0 of x_start the pairs
// of a pass whose start dwell is planned are not smoothed (as on a strip). One pass on the pass's
// own row, every cell fitted, is the strip's plan (ScanPlanner::Fit) to round-off.

#include <Eigen/Dense>
#include <vector>

#include "curesim/control/scan_plan.hpp"

namespace curesim::control {

struct RasterPlanSettings {
  ScanPlanSettings scan;       // x_start .. x_end are the pass-local range
  std::vector<double> pass_y;  // y of each pass [m], in path order
  int column_stride = 1;       // fit every this many cells along x
  int row_stride = 1;          // ... and across
};

struct RasterPlan {
  int pass = 0;
  // The current pass in its local coordinate, for ScanPlanner::Walk (its `delivered` is empty).
  ScanPlan current;
  Eigen::VectorXd fit_delivered;  // P_j on the fitted cells
  // passes x (S + 2): [w_0, rho on every grid segment, w_E] of each pass (0 for the past ones and
  // for the current pass's segments behind the source): the next fit's warm start.
  Eigen::VectorXd packed;
  int iterations = 0;
  bool converged = false;
};

class RasterScanPlanner {
 public:
  // `x` the cell centres along x (nx), `y` across (ny); fields are row-major over (y, x).
  // Throws std::invalid_argument for invalid settings or no passes.
  RasterScanPlanner(Eigen::VectorXd x, Eigen::VectorXd y, RasterPlanSettings settings);

  // Fits the plan from local position `xi` on `pass` for the needs, absorption and dose of every
  // cell; `previous_packed` the last plan's `packed` (another size: none, a cold start with the
  // bleaching fixed point iterated three more times); `amplitude_now` for the ramp-down at the end.
  RasterPlan Fit(int pass, double xi, const Eigen::VectorXd& need,
                 const Eigen::VectorXd& absorption, const Eigen::VectorXd& dose,
                 const Eigen::VectorXd& previous_packed, double amplitude_now) const;

  // The current pass's plan at `xi` read from a packed plan, without fitting.
  ScanPlan Current(int pass, double xi, const Eigen::VectorXd& packed) const;

  // The pass-local coordinate of x on `pass`, and its inverse (the same map).
  double Local(int pass, double x) const;
  int passes() const { return static_cast<int>(settings_.pass_y.size()); }
  int num_grid_segments() const { return static_cast<int>(grid_.size()) - 1; }
  // Flat indices (iy nx + ix) of the fitted cells.
  const std::vector<Eigen::Index>& fit_cells() const { return fit_cells_; }
  // For every cell, the fitted cell nearest to it (row and column clamped to the fitted ones).
  const std::vector<Eigen::Index>& nearest_fit() const { return nearest_fit_; }
  // The K^2 integral of the header: integral_0^s d0^4 / (t^2 + c^2)^2 dt.
  static double SquareIntegral(double s, double c, double d0);

 private:
  struct Layout;
  Layout MakeLayout(int pass, double xi) const;
  double PreviousAt(const Eigen::VectorXd& packed, int pass, int index) const;

  Eigen::VectorXd x_;
  Eigen::VectorXd y_;
  RasterPlanSettings settings_;
  ScanPlanner strip_;  // the strip's slew and ramp arithmetic
  Eigen::VectorXd grid_;
  std::vector<Eigen::Index> fit_cells_;
  std::vector<Eigen::Index> nearest_fit_;
  // Per pass: per fitted cell, c and local xi; per fitted cell and grid node, (d0^2 / c)
  // atan((b_i - xi) / c) and the K^2 integral from xi to b_i.
  std::vector<Eigen::VectorXd> c_;
  std::vector<Eigen::VectorXd> xi_;
  std::vector<Eigen::MatrixXd> atan_;
  std::vector<Eigen::MatrixXd> square_;
};

}  // namespace curesim::control
