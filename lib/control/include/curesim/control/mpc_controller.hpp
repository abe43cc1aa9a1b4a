#pragma once
// `controller.type: mpc`: the linearised model-predictive controller of paper Eqs. 7-31 around a
// whole-scan plan (docs/mpc.md sections 8-10; the numerical core is in sections 1-6).
//
// Every control step, from the estimate only (monomer m_j and absorption eta_j; never the plant):
//   1. dose D_j += integral over the last period of eta_j I_p(x_j; applied input) dt, the
//      controller's own record; bleaching beta_j = exp(-phi_q eps D_j / 2);
//   2. need N_j = max(0, ln(m_target / m_j) / kappa), m_target = 1 - set point: the effective
//      exposure that puts cell j on target (kappa < 0);
//   3. plan (scan_plan.hpp): non-negative fit of start dwell, delivery density and end dwell on
//      the true kernel, then its least-time walk over H_p steps: U_plan(k+i) = (u_plan, x_plan);
//   4. reference along the plan: m_ref(k+1+i) = m + c o (m_lin(z_plan)(k+1+i) - m), where m_lin is
//      the linearised triangle model's own prediction for the plan's increments z_plan (so that
//      z = z_plan reproduces it exactly), and c_j = 1 + gamma (N_j / P_j - 1) in [0, 3] asks the
//      horizon for the share of the need that the plan's delivery P_j (true kernel, tails
//      included) misses;
//   5. QP (mpc_qp.hpp, qp_solver.hpp) linearised about U0 = (max(u_plan, floor u_max), x_plan) at
//      the middle of the control horizon,
//        V(z) = sum_i e_i' Q_i e_i + (z - z_plan)' R (z - z_plan) - c_p x_a(k+H_u-1) / (v_max
//        dt_c),
//      Q_i = q on the footprint cells in [x_start, x_end] (times `under_cure_weight` behind the
//      source where c_j > 1), R = diag(r_u / u_max^2, r_x / (v_max dt_c)^2); bounds u_m in
//      [0, u_max], x_a <= x_end, dx_a in [v_min, v_max] dt_c and the power slew on phi,
//      sqrt(u^2 - s u_max^2) - u <= du_m <= sqrt(u^2 + s u_max^2) - u at the planned u;
//   6. guards: hold at x_start while the plan's start dwell lasts; keep moving at v_max when the
//      power is off before x_end; within half a step of x_end land on it and follow the plan's end
//      ramp until the power is 0.
// A solve that does not converge is data: the plan's own first input (feasible by construction,
// `PlannedInput`) is applied and SolveReport says so (fallback, status, method, evaluations, cost;
// the status codes are tabled in signals/control_step.hpp and docs/mpc.md section 9). A non-finite
// estimate holds the previous input with status kInvalidEstimate.
//
// `formulation: paper` is Eqs. 27-29 literally: m_ref = 1 - set point at every step and cell,
// Q = q on the footprint, R on the increments themselves, linearised about U(k-1), no bleaching in
// the model, no plan and no guards except power off at x_end; fallback: the previous input held.
// It does not regulate (docs/mpc.md section 10).
//
// On a panel scanned on a raster path (docs/mpc.md section 12) the same steps run on the current
// pass in its local coordinate xi (xi = x forward, x_start + x_end - x back), the velocity being
// the speed along the path: the source model is the pass's per-cell triangle
// (TriangularSource::AcrossThePass), the plan is raster_plan.hpp's plan of every remaining pass,
// refitted at each pass's start and end and every few steps between (read back from the last fit
// otherwise, with c_j held at the fitted cell nearest to each cell), Q covers the footprint's
// cells in the scanned area, and in a turn the path sets the input (the controller only keeps its
// dose record).

#include <Eigen/Dense>
#include <optional>
#include <vector>

#include "curesim/config/scenario.hpp"
#include "curesim/control/condensed_prediction.hpp"
#include "curesim/control/control_step.hpp"
#include "curesim/control/dose_tracker.hpp"
#include "curesim/control/mpc_qp.hpp"
#include "curesim/control/qp_solver.hpp"
#include "curesim/control/raster_plan.hpp"
#include "curesim/control/reduced_cure_model.hpp"
#include "curesim/control/scan_plan.hpp"
#include "curesim/signals/estimate.hpp"

namespace curesim::control {

// The controller's memory between steps.
struct MpcState {
  Eigen::VectorXd dose;        // photon dose D_j of each cell, from the applied inputs and the
                               // absorption estimate [einstein/m^2]
  Eigen::VectorXd plan;        // the last whole-scan plan (warm start of the next fit)
  Eigen::VectorXd warm_start;  // shifted previous QP solution, empty at first
  // A panel's only:
  Eigen::VectorXd correction;  // c_j of the last fit, every cell
  int pass = -1;               // the pass of the last step (-1: none yet)
  int steps_since_fit = 0;     // control steps since the plan was last fitted
  bool at_end = false;         // the last step was at its pass's end
  double x_m = 0.0;            // the source's point at the last step, for the dose
  double y_m = 0.0;
};
using MpcStep = ControlStep<MpcState>;

// What a step derives from the estimate before its QP (steps 1-3 above).
struct MpcPreparation {
  double position_m = 0.0;                // source position, clamped to [x_start, x_end]
  signals::ActuatorInput previous_input;  // applied over the period that just ended
  double previous_amplitude = 0.0;        // u_m of the applied power
  bool at_end = false;                    // within half a step of x_end
  Eigen::VectorXd dose;                   // D_j after the period that just ended [einstein/m^2]
  Eigen::VectorXd monomer;                // estimate, clipped to (0, 1]
  Eigen::VectorXd absorption;             // estimate, clipped to >= 0
  Eigen::VectorXd need;                   // N_j (tracking only; a strip's on [x_start, x_end])
  ScanPlan plan;                          // (tracking only)
  PlannedInputs walk;                     // H_p steps of the plan (tracking only)
  // A panel's only (position_m is then the pass-local xi):
  int pass = 0;
  double source_x_m = 0.0;  // the source's point on the panel
  double source_y_m = 0.0;
  bool turning = false;           // the path sets the input; no plan, no QP
  bool refitted = false;          // the plan was fitted at this step
  Eigen::VectorXd raster_packed;  // every pass's plan (RasterPlan::packed)
  Eigen::VectorXd correction;     // c_j, every cell
};

class MpcController {
 public:
  // Throws std::invalid_argument if the scenario's numbers are inconsistent for the controller.
  explicit MpcController(const config::Scenario& scenario);

  MpcState Initial() const;
  MpcStep Compute(const MpcState& state, const signals::Estimate& estimate,
                  const signals::ControlContext& context) const;

  // Steps 1-3. The estimate must be finite and of the model's size.
  MpcPreparation Prepare(const MpcState& state, const signals::Estimate& estimate,
                         const signals::ControlContext& context) const;
  // The plan's first move with the guards applied: the tracking formulation's safe input.
  signals::ActuatorInput PlannedInput(const MpcPreparation& prep) const;

  const ScanPlanner& planner() const { return planner_; }
  bool on_panel() const { return panel_; }
  // The panel's planner (on_panel() only).
  const RasterScanPlanner& raster_planner() const { return *raster_; }
  const ReducedCureModel& model() const { return model_; }
  double amplitude_max() const { return amplitude_max_; }

 private:
  MpcStep ComputeTracking(const MpcState& state, MpcPreparation prep) const;
  MpcStep ComputePaper(const MpcState& state, MpcPreparation prep) const;
  // Prepare on a panel: the dose along the path, the need, the raster plan and its walk.
  void PreparePanel(const MpcState& state, const signals::ControlContext& context,
                    MpcPreparation& prep) const;
  // The reduced model the prediction uses: the strip's, or the current pass's.
  const ReducedCureModel& ModelOf(const MpcPreparation& prep) const;
  // The condensed prediction from U(k-1) of the reduced model with `gain`, linearised about
  // `linearised_about` (both formulations).
  CondensedPrediction Predict(const MpcPreparation& prep, const Eigen::VectorXd& gain,
                              const SourceInput& linearised_about) const;
  // R and the input and increment bounds, the same in both formulations (docs/mpc.md section 9);
  // the reference and Q are each formulation's own.
  MpcQpSpec CommonSpec() const;
  // The tracking formulation's pieces, in the order of steps 4-6.
  Eigen::VectorXd PlanIncrements(const MpcPreparation& prep) const;           // z_plan
  CondensedPrediction PredictAboutThePlan(const MpcPreparation& prep) const;  // U0, gain
  // c_j on `cells` (the footprint: the only cells the QP weights).
  Eigen::VectorXd NeedCorrection(const MpcPreparation& prep,
                                 const std::vector<Eigen::Index>& cells) const;
  MpcQpSpec TrackingSpec(const MpcPreparation& prep, const CondensedPrediction& prediction,
                         const Eigen::VectorXd& z_plan) const;  // m_ref, Q
  // (z - z_plan)' R (z - z_plan), the progress reward and the power slew at the planned amplitude.
  void AddPlanTerms(const MpcPreparation& prep, const Eigen::VectorXd& z_plan, QpProblem& qp) const;
  // The input (guards or fallback), the report and the memory for the next step; `solution` null
  // where the guards set the input and no QP was solved.
  MpcStep TrackingStep(const MpcState& state, MpcPreparation prep,
                       const QpSolution* solution) const;
  // At x_start with the plan's start dwell still to deliver.
  bool InStartDwell(const MpcPreparation& prep) const;
  // Step 6 on an amplitude and a position increment.
  signals::ActuatorInput Guard(const MpcPreparation& prep, double amplitude, double dx) const;

  config::MpcConfig config_;
  bool panel_;
  Eigen::Index num_cells_;  // nx ny
  int prediction_horizon_;
  int control_horizon_;
  Eigen::VectorXd x_;
  double distance_;
  double photon_energy_;
  double kappa_;
  double bleach_rate_;
  double amplitude_max_;
  double power_max_;
  double velocity_min_;
  double velocity_max_;
  double control_dt_;
  DoseTracker dose_tracker_;
  double x_start_;
  double x_end_;
  double power_slew_;
  double target_monomer_;
  ReducedCureModel model_;
  ScanPlanner planner_;
  QpSolverOptions solver_options_;
  // A panel's only:
  Eigen::VectorXd y_;  // row centres
  std::vector<double> pass_y_;
  double y_first_ = 0.0;  // the scanned area across: [y_first_, y_last_]
  double y_last_ = 0.0;
  std::vector<ReducedCureModel> pass_models_;  // per pass, over every cell
  std::optional<RasterScanPlanner> raster_;
};

}  // namespace curesim::control
