#pragma once
// The whole-scan plan that gives the MPC's short horizon its lookahead (docs/mpc.md section 8).
//
// Exposure. Without bleaching the cure of cell j is ln m_j = kappa E_j with the exposure
// E_j = integral of sqrt(eta_j I_p(x_j, t)) dt [sqrt(einstein/(m^2 s)) s]. A source of amplitude
// u_m = sqrt(phi / (pi d0^2 E_ph)) at x_a gives sqrt(eta_j I_p) = sqrt(eta_j) u_m K(x_j - x_a),
//   K(s) = d0^2 / (s^2 + d0^2)                       (the true Lambertian kernel, peak 1, area pi
//   d0).
// With bleaching the increments are weighted by beta_j = exp(-a D_j), a = phi_q eps / 2, D_j the
// photon dose, dD_j/dt = eta_j u_m^2 K^2.
//
// The plan describes the rest of the scan, from the current position p to x_end, by
//   * a start dwell: exposure mass w_0 = integral u_m dt delivered at p before moving on;
//   * a delivery density rho_s >= 0 [amplitude s / m] = u_m / v on each segment [b_s, b_s+1] of a
//     fixed grid of `node_spacing` on [x_start, x_end] (the first segment starts at p);
//   * an end dwell w_E at x_end, at least the exposure of the power's slew-limited ramp-down there.
// The effective exposure the plan gives cell j is linear in these variables,
//   P_j = sqrt(eta_j) [ beta_j0 K(x_j - p) w_0 + sum_s beta_js rho_s Kint_s(x_j) + beta_jE K(x_j -
//   x_end) w_E ], Kint_s(x) = integral_{b_s}^{b_s+1} K(x - y) dy = d0 [atan((b_s+1 - x)/d0) -
//   atan((b_s - x)/d0)],
// the bleaching factors beta_j. being evaluated along the previous plan's dose (a fixed point that
// the receding re-fit converges). The fit is non-negative least squares over the cells with centres
// in [x_start, x_end], less those more than fit_reach_behind behind p (at 4 d0 the rest of the path
// gives such a cell at most K = 1/17 of the peak, so its row weighs < 0.4 % of a reached cell's in
// the normal matrix, and it lies outside the MPC's footprint, where alone `delivered` is read),
// against each cell's remaining need N_j,
//   minimise sum_j (P_j - N_j)^2 + lambda sum_s (rho_s - rho_s+1)^2,   w_0, rho, w_E >= 0,
// with lambda = smoothing * (mean diagonal of the fit's normal matrix over the segments).
//
// Timing (Walk). The plan fixes the density, not the speed: the least-time execution of density
// rho with u_m <= u_max and v <= v_max is u_m = min(u_max, rho v_max), v = u_m / rho (the paper's
// two modes: speed-limited with power regulated, or power-limited with speed regulated). Walk plays
// the plan forward in control steps with the power slew limit (on phi, so on u_m^2), spending each
// step's exposure budget u_m dt first on the start dwell, then along the density (at most v_max dt
// of travel), then on the end dwell, and ramping the power down at x_end so that the end dwell is
// used up when it reaches zero.

#include <Eigen/Dense>
#include <limits>
#include <string>
#include <vector>

namespace curesim::control {

// Fit carries the bleaching factors from one variable to the next as a running product of
// exp(-x), by plant::ExpOfSmall, while the step's exponent x stays under kSmallBleachExponent
// (scan_plan.cpp); above it, or at the first variable, it takes the library's exp afresh.
inline constexpr double kSmallBleachExponent = 1e-2;

struct ScanPlanSettings {
  double x_start_m = 0.2;
  double x_end_m = 1.2;
  double node_spacing_m = 0.02;  // rounded so that whole segments tile [x_start, x_end]
  double smoothing = 1e-3;
  double distance_m = 0.05;    // d0
  double bleach_rate = 0.0;    // a = phi_q eps / 2 [m^2/einstein]; 0 without bleaching
  double amplitude_max = 0.0;  // u_max [sqrt(einstein/(m^2 s))]
  double velocity_max = 0.2;   // m/s
  double control_period_s = 0.05;
  double power_slew = 0.2;  // fraction of phi_max per control step
  // The fit leaves out the cells more than this far behind p [m] (infinity: none; the header note).
  double fit_reach_behind_m = std::numeric_limits<double>::infinity();

  // True if the planner can work with these settings; otherwise false, and `error` (if not null)
  // names the first field out of bounds and the bound, e.g. "amplitude_max = 0 must be > 0".
  bool IsValid(std::string* error) const;
};

struct ScanPlan {
  double position_m = 0.0;    // p, where the remaining path starts
  Eigen::VectorXd breaks;     // S + 1 segment boundaries, p .. x_end (S = 0 at x_end)
  Eigen::VectorXd density;    // S densities rho_s [amplitude s / m]
  double start_dwell = 0.0;   // w_0 [amplitude s] at p
  double end_dwell = 0.0;     // w_E [amplitude s] at x_end, ramp-down included
  Eigen::VectorXd delivered;  // P_j for every fitted cell (0 elsewhere)
  int iterations = 0;         // active-set iterations of the last fit
  bool converged = false;
  // [w_0, rho on every grid segment (0 behind p), w_E]: ControllerState::plan, the next warm start.
  Eigen::VectorXd packed;
};

// The plan played forward: amplitude over control step i and position at its end.
struct PlannedInputs {
  Eigen::VectorXd amplitude;         // u_m(k+i) [sqrt(einstein/(m^2 s))]
  Eigen::VectorXd position;          // x_a at the end of step i [m]
  Eigen::VectorXd start_dwell_left;  // w_0 still to deliver after step i
};

class ScanPlanner {
 public:
  // Throws std::invalid_argument, with IsValid's message, for invalid settings.
  ScanPlanner(Eigen::VectorXd cell_centres_m, const ScanPlanSettings& settings);

  // Fits the plan from `position_m` for the needs N_j (>= 0, every cell; only those in
  // [x_start, x_end] are fitted), absorption eta_j and dose D_j. `previous_packed` is the last
  // plan's `packed` (empty: none; the bleaching fixed point is then left to the next steps' fits).
  // `amplitude_now` is the source's amplitude, for the ramp-down when it is already at x_end.
  ScanPlan Fit(double position_m, const Eigen::VectorXd& need, const Eigen::VectorXd& absorption,
               const Eigen::VectorXd& dose, const Eigen::VectorXd& previous_packed,
               double amplitude_now) const;

  // The plan's first `steps` control steps, from amplitude `amplitude_now` (see the header note).
  PlannedInputs Walk(const ScanPlan& plan, double amplitude_now, int steps) const;

  // Exposure mass [amplitude s] delivered at a point while the amplitude ramps from `amplitude`
  // to 0 at the maximum power slew, the steps after the current one.
  double RampDownExposure(double amplitude) const;
  // The amplitude interval reachable in one control step from `amplitude` (slew on phi ~ u_m^2).
  double SlewUp(double amplitude) const;
  double SlewDown(double amplitude) const;

  // Within this distance of x_end [m] (half a step at v_max) the source counts as arrived: the
  // plan has only the end dwell and the next step lands on x_end.
  double NearEnd() const { return 0.5 * settings_.velocity_max * settings_.control_period_s; }

  int num_grid_segments() const { return static_cast<int>(grid_.size()) - 1; }
  const ScanPlanSettings& settings() const { return settings_; }

 private:
  ScanPlan FitOnce(double position_m, const Eigen::VectorXd& need,
                   const Eigen::VectorXd& absorption, const Eigen::VectorXd& dose,
                   const Eigen::VectorXd& previous_packed, double amplitude_now) const;
  // FitOnce's steps (the header note): the layout of the remaining path and of the variables, the
  // exposure of every variable on every fitted cell, the smoothing of the normal equations, the
  // warm start from the previous plan, and the plan read back from the solution.
  struct FitLayout;
  struct PreviousPlan;
  struct FitSystem;
  FitLayout Layout(double position_m) const;
  Eigen::VectorXd Breaks(const FitLayout& layout) const;
  FitSystem Exposures(const FitLayout& layout, const PreviousPlan& previous,
                      const Eigen::VectorXd& need, const Eigen::VectorXd& absorption,
                      const Eigen::VectorXd& dose, double end_minimum) const;
  void Regularise(const FitLayout& layout, const Eigen::VectorXd& breaks, Eigen::MatrixXd& h) const;
  Eigen::VectorXd WarmStart(const FitLayout& layout, const PreviousPlan& previous,
                            double end_minimum) const;
  void Unpack(const FitLayout& layout, const FitSystem& system, const Eigen::VectorXd& v,
              double end_minimum, ScanPlan& plan) const;
  // Walk's steps (the header note): at x_end the end ramp; elsewhere the step's power target (the
  // start dwell's, or the density's with the look-ahead), slewed, then the exposure budget spent.
  struct WalkState;
  void RampDownAtTheEnd(WalkState& w) const;
  double StartDwellTarget(const ScanPlan& plan, const WalkState& w) const;
  double DensityTarget(const ScanPlan& plan, const WalkState& w) const;
  void Advance(const ScanPlan& plan, WalkState& w) const;

  Eigen::VectorXd x_;                    // all cell centres
  std::vector<Eigen::Index> fit_cells_;  // cells with centres in [x_start, x_end]
  Eigen::VectorXd grid_;                 // grid nodes x_start .. x_end
  Eigen::MatrixXd atan_;                 // |fit| x nodes: d0 atan((y_i - x_j) / d0)
  Eigen::MatrixXd square_;               // |fit| x nodes: integral of K^2 from 0 to y_i - x_j
  Eigen::MatrixXd atan_increment_;       // |fit| x segments: atan_ at the end less at the start
  Eigen::MatrixXd square_increment_;     // |fit| x segments: the same of square_
  ScanPlanSettings settings_;
};

}  // namespace curesim::control
