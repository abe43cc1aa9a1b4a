// The MPC controller: plan, reference, QP, guards (see the header and docs/mpc.md).
#include "curesim/control/mpc_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "curesim/control/condensed_prediction.hpp"
#include "curesim/control/mpc_qp.hpp"
#include "curesim/control/triangular_source.hpp"
#include "curesim/plant/grid.hpp"
#include "curesim/plant/physics.hpp"

namespace curesim::control {
namespace {

constexpr double kMonomerFloor = 1e-9;
constexpr double kCorrectionMax = 3.0;
constexpr double kPowerOffFraction = 1e-3;  // below this fraction of phi_max the lamp is off
// On a panel, cells whose triangle's peak factor (d0 / c)^2 on the current pass is below this are
// outside the footprint: |dy| > 2 d0, beyond the pass's half-way line to a neighbour 0.1 m away.
constexpr double kPanelPeakCutoff = 0.2;
// A panel's plan (every remaining pass, ~250 variables at first) is refitted every this many
// control steps, besides at each pass's start and end; in between it is read back from the last
// fit. A constant, not a key: a new key would change every run file's recorded scenario.
constexpr int kPanelRefitSteps = 5;

ScanPlanSettings PlanSettings(const config::Scenario& s, double amplitude_max) {
  ScanPlanSettings p;
  p.x_start_m = s.actuator.x_start;
  p.x_end_m = s.actuator.x_end;
  p.node_spacing_m = s.controller.mpc.plan.node_spacing;
  p.smoothing = s.controller.mpc.plan.smoothing;
  p.distance_m = s.source.distance;
  p.bleach_rate = plant::BleachRate(s.material);
  p.amplitude_max = amplitude_max;
  p.velocity_max = s.actuator.velocity_max;
  p.control_period_s = s.time.control_dt;
  p.power_slew = s.actuator.power_slew_max;
  p.fit_reach_behind_m = 4.0 * p.distance_m;  // scan_plan.hpp's header note
  return p;
}

double HalfWidth(const config::Scenario& s) {
  const double w = s.controller.mpc.half_width;
  return w > 0.0 ? w : AreaMatchedHalfWidth(s.source.distance);
}

RasterPlanSettings RasterSettings(const config::Scenario& s, double amplitude_max) {
  RasterPlanSettings r;
  r.scan = PlanSettings(s, amplitude_max);
  r.pass_y = config::PassPositions(s);
  const double dx = s.target.length / s.target.cells;
  const double dy = s.target.width / s.target.cells_across;
  const double spacing = s.controller.mpc.plan.node_spacing;
  r.column_stride = std::max(1, static_cast<int>(std::lround(spacing / dx)));
  r.row_stride = std::max(1, static_cast<int>(std::lround(spacing / dy)));
  return r;
}

signals::SolveReport::Status ReportStatus(QpStatus status) {
  switch (status) {
    case QpStatus::kSolved:
      return signals::SolveReport::kSolved;
    case QpStatus::kMaxIterations:
      return signals::SolveReport::kMaxIterations;
    case QpStatus::kInfeasible:
      return signals::SolveReport::kInfeasible;
    case QpStatus::kInvalidProblem:
      return signals::SolveReport::kInvalidProblem;
    case QpStatus::kFailed:
      break;
  }
  return signals::SolveReport::kFailed;
}

signals::SolveReport::Method ReportMethod(QpMethod method) {
  switch (method) {
    case QpMethod::kActiveSet:
      return signals::SolveReport::Method::kActiveSet;
    case QpMethod::kPolished:
      return signals::SolveReport::Method::kPolished;
    case QpMethod::kSlsqp:
      return signals::SolveReport::Method::kSlsqp;
    case QpMethod::kNone:
      break;
  }
  return signals::SolveReport::Method::kNone;
}

signals::SolveReport Report(const QpSolution& solution) {
  signals::SolveReport report;
  report.status = ReportStatus(solution.status);
  report.method = ReportMethod(solution.method);
  report.iterations = solution.iterations;
  report.cost = solution.cost;
  report.fallback = !solution.converged;
  return report;
}

}  // namespace

MpcController::MpcController(const config::Scenario& s)
    : config_(s.controller.mpc),
      panel_(s.target.cells_across > 1),
      num_cells_(static_cast<Eigen::Index>(s.target.cells) * s.target.cells_across),
      prediction_horizon_(s.controller.horizon.prediction),
      control_horizon_(s.controller.horizon.control),
      x_(plant::CellCentres(s.target.length, s.target.cells)),
      distance_(s.source.distance),
      photon_energy_(plant::PhotonEnergyPerMole(s.source.wavelength)),
      kappa_(plant::KineticFactor(s.material)),
      bleach_rate_(plant::BleachRate(s.material)),
      amplitude_max_(AmplitudeFromPower(s.source.power_max, s.source.distance, photon_energy_)),
      power_max_(s.source.power_max),
      velocity_min_(s.actuator.velocity_min),
      velocity_max_(s.actuator.velocity_max),
      control_dt_(s.time.control_dt),
      dose_tracker_(s),
      x_start_(s.actuator.x_start),
      x_end_(s.actuator.x_end),
      power_slew_(s.actuator.power_slew_max),
      target_monomer_(1.0 - s.setpoint.cure),
      model_(TriangularSource(x_, HalfWidth(s)), kappa_, s.time.control_dt),
      planner_(x_, PlanSettings(s, amplitude_max_)) {
  if (control_horizon_ > prediction_horizon_) {
    throw std::invalid_argument(
        "mpc: controller.horizon.control = " + std::to_string(control_horizon_) +
        " must be <= controller.horizon.prediction = " + std::to_string(prediction_horizon_));
  }
  solver_options_.max_iterations = config_.solver.max_iterations;
  solver_options_.step_relative_tolerance = config_.solver.tolerance;
  solver_options_.cost_relative_tolerance = 1e-2 * config_.solver.tolerance;
  if (!panel_) return;
  y_ = plant::RowCentres(s.target);
  pass_y_ = config::PassPositions(s);
  y_first_ = *std::min_element(pass_y_.begin(), pass_y_.end());
  y_last_ = *std::max_element(pass_y_.begin(), pass_y_.end());
  raster_.emplace(x_, y_, RasterSettings(s, amplitude_max_));
  const Eigen::Index nx = x_.size();
  for (int q = 0; q < static_cast<int>(pass_y_.size()); ++q) {
    Eigen::VectorXd xi(num_cells_);
    Eigen::VectorXd dy(num_cells_);
    for (Eigen::Index j = 0; j < num_cells_; ++j) {
      xi(j) = raster_->Local(q, x_(j % nx));
      dy(j) = y_(j / nx) - pass_y_[static_cast<std::size_t>(q)];
    }
    pass_models_.emplace_back(TriangularSource::AcrossThePass(std::move(xi), dy, distance_,
                                                              HalfWidth(s), kPanelPeakCutoff),
                              kappa_, s.time.control_dt);
  }
}

const ReducedCureModel& MpcController::ModelOf(const MpcPreparation& prep) const {
  return panel_ ? pass_models_[static_cast<std::size_t>(prep.pass)] : model_;
}

MpcState MpcController::Initial() const {
  MpcState state;
  state.dose = Eigen::VectorXd::Zero(num_cells_);
  if (panel_) {
    state.x_m = x_start_;
    state.y_m = pass_y_.front();
  }
  return state;
}

MpcPreparation MpcController::Prepare(const MpcState& state, const signals::Estimate& estimate,
                                      const signals::ControlContext& context) const {
  const Eigen::Index n = num_cells_;
  MpcPreparation prep;
  if (panel_) {
    prep.previous_input = context.previous_input;
    prep.previous_amplitude =
        AmplitudeFromPower(context.previous_input.power_w, distance_, photon_energy_);
    prep.monomer = estimate.monomer.cwiseMax(kMonomerFloor).cwiseMin(1.0);
    prep.absorption = estimate.absorption.cwiseMax(0.0);
    prep.dose = state.dose.size() == n ? state.dose : Eigen::VectorXd::Zero(n);
    PreparePanel(state, context, prep);
    return prep;
  }
  prep.position_m = std::clamp(context.source_position_m, x_start_, x_end_);
  prep.previous_input = context.previous_input;
  prep.previous_amplitude =
      AmplitudeFromPower(context.previous_input.power_w, distance_, photon_energy_);
  prep.at_end = prep.position_m >= x_end_ - planner_.NearEnd();
  prep.monomer = estimate.monomer.cwiseMax(kMonomerFloor).cwiseMin(1.0);
  prep.absorption = estimate.absorption.cwiseMax(0.0);
  prep.dose = state.dose.size() == n ? state.dose : Eigen::VectorXd::Zero(n);
  dose_tracker_.Add(prep.dose, context.previous_input, context.source_position_m, prep.absorption);
  if (config_.formulation == config::MpcFormulation::kPaper) return prep;

  // N_j on the scan range, the only cells the fit (scan_plan.hpp) and c_j read; 0 elsewhere.
  prep.need = Eigen::VectorXd::Zero(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (x_(j) < x_start_ || x_(j) > x_end_) continue;
    prep.need(j) = std::max(0.0, std::log(target_monomer_ / prep.monomer(j)) / kappa_);
  }
  prep.plan = planner_.Fit(prep.position_m, prep.need, prep.absorption, prep.dose, state.plan,
                           prep.previous_amplitude);
  prep.walk = planner_.Walk(prep.plan, prep.previous_amplitude, prediction_horizon_);
  return prep;
}

void MpcController::PreparePanel(const MpcState& state, const signals::ControlContext& context,
                                 MpcPreparation& prep) const {
  const Eigen::Index n = num_cells_;
  dose_tracker_.AddAlong(prep.dose, context.previous_input, state.x_m, state.y_m,
                         context.source_position_m, context.source_position_y_m, prep.absorption);
  const int last_pass = static_cast<int>(pass_y_.size()) - 1;
  prep.pass = std::clamp(context.pass, 0, last_pass);
  prep.turning = context.turning;
  prep.source_x_m = context.source_position_m;
  prep.source_y_m = context.source_position_y_m;
  prep.position_m =
      std::clamp(raster_->Local(prep.pass, context.source_position_m), x_start_, x_end_);
  prep.at_end = prep.position_m >= x_end_ - planner_.NearEnd();
  prep.raster_packed = state.plan;
  prep.correction = state.correction;
  if (prep.turning) return;

  prep.need.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    prep.need(j) = std::max(0.0, std::log(target_monomer_ / prep.monomer(j)) / kappa_);
  }
  const bool have_plan =
      state.plan.size() ==
          static_cast<Eigen::Index>(raster_->num_grid_segments() + 2) * raster_->passes() &&
      state.correction.size() == n;
  const bool refit = !have_plan || state.pass != prep.pass || (prep.at_end && !state.at_end) ||
                     state.steps_since_fit + 1 >= kPanelRefitSteps;
  if (refit) {
    RasterPlan fit = raster_->Fit(prep.pass, prep.position_m, prep.need, prep.absorption, prep.dose,
                                  state.plan, prep.previous_amplitude);
    prep.refitted = true;
    prep.plan = std::move(fit.current);
    prep.raster_packed = std::move(fit.packed);
    // c_j on the fitted cells, carried to every cell from the nearest one.
    const std::vector<Eigen::Index>& cells = raster_->fit_cells();
    Eigen::VectorXd fitted(static_cast<Eigen::Index>(cells.size()));
    for (std::size_t r = 0; r < cells.size(); ++r) {
      const double need = prep.need(cells[r]);
      const double delivered = fit.fit_delivered(static_cast<Eigen::Index>(r));
      double c = 1.0;
      if (delivered > 1e-12) {
        c = std::clamp(1.0 + config_.need_correction * (need / delivered - 1.0), 0.0,
                       kCorrectionMax);
      } else if (need > 0.0) {
        c = 1.0 + config_.need_correction * (kCorrectionMax - 1.0);
      }
      fitted(static_cast<Eigen::Index>(r)) = c;
    }
    prep.correction.resize(n);
    const std::vector<Eigen::Index>& nearest = raster_->nearest_fit();
    for (Eigen::Index j = 0; j < n; ++j) {
      prep.correction(j) = fitted(nearest[static_cast<std::size_t>(j)]);
    }
  } else {
    prep.plan = raster_->Current(prep.pass, prep.position_m, state.plan);
  }
  prep.walk = planner_.Walk(prep.plan, prep.previous_amplitude, prediction_horizon_);
}

bool MpcController::InStartDwell(const MpcPreparation& prep) const {
  return prep.position_m <= x_start_ + plant::kArrivalTolerance_m &&
         prep.walk.start_dwell_left.size() > 0 && prep.walk.start_dwell_left(0) > 0.0;
}

signals::ActuatorInput MpcController::Guard(const MpcPreparation& prep, double amplitude,
                                            double dx) const {
  double u = std::clamp(amplitude, 0.0, amplitude_max_);
  if (prep.at_end) {
    dx = x_end_ - prep.position_m;  // land on x_end and stay there
    u = prep.walk.amplitude.size() > 0 ? prep.walk.amplitude(0) : 0.0;  // the end ramp
  } else {
    if (InStartDwell(prep)) {
      dx = 0.0;                    // the start dwell first,
      u = prep.walk.amplitude(0);  // at the plan's slew-limited ramp to full power
    }
    if (PowerFromAmplitude(u, distance_, photon_energy_) < kPowerOffFraction * power_max_) {
      dx = velocity_max_ * control_dt_;  // nothing is delivered: moving on costs nothing
    }
  }
  double power = PowerFromAmplitude(u, distance_, photon_energy_);
  if (power < 1e-9 * power_max_) power = 0.0;
  return {power, std::clamp(dx / control_dt_, velocity_min_, velocity_max_)};
}

signals::ActuatorInput MpcController::PlannedInput(const MpcPreparation& prep) const {
  return Guard(prep, prep.walk.amplitude(0), prep.walk.position(0) - prep.position_m);
}

MpcStep MpcController::Compute(const MpcState& state, const signals::Estimate& estimate,
                               const signals::ControlContext& context) const {
  const Eigen::Index n = num_cells_;
  const bool usable = estimate.monomer.size() == n && estimate.absorption.size() == n &&
                      estimate.monomer.allFinite() && estimate.absorption.allFinite();
  if (!usable) {
    // No estimate to work from: hold the lamp as it is (off at x_end) and say so.
    MpcStep step;
    step.state = state;
    step.input = context.previous_input;
    const bool at_end =
        panel_ ? context.at_pass_end : context.source_position_m >= x_end_ - planner_.NearEnd();
    if (at_end) step.input = {0.0, 0.0};
    if (panel_) {
      step.state.x_m = context.source_position_m;
      step.state.y_m = context.source_position_y_m;
    }
    step.report.status = signals::SolveReport::kInvalidEstimate;
    step.report.fallback = true;
    return step;
  }
  MpcPreparation prep = Prepare(state, estimate, context);
  if (prep.turning) {
    // The path sets the input in a turn; keep the dose record and the plan.
    MpcStep step;
    step.state = state;
    step.state.dose = std::move(prep.dose);
    step.state.x_m = context.source_position_m;
    step.state.y_m = context.source_position_y_m;
    step.input = {0.0, 0.0};
    return step;
  }
  return config_.formulation == config::MpcFormulation::kPaper
             ? ComputePaper(state, std::move(prep))
             : ComputeTracking(state, std::move(prep));
}

// Steps 4-6 of the header (1-3 are Prepare).
MpcStep MpcController::ComputeTracking(const MpcState& state, MpcPreparation prep) const {
  // At x_end and in the start dwell the guards set both the amplitude and the step whatever the
  // QP would answer (Guard): no QP is solved there (status 0, not run).
  if (prep.at_end || InStartDwell(prep)) return TrackingStep(state, std::move(prep), nullptr);
  const Eigen::VectorXd z_plan = PlanIncrements(prep);
  const CondensedPrediction prediction = PredictAboutThePlan(prep);
  const MpcQpSpec spec = TrackingSpec(prep, prediction, z_plan);
  QpProblem qp = BuildMpcQp(prediction, spec);
  AddPlanTerms(prep, z_plan, qp);
  const QpSolution solution = SolveQp(qp, z_plan, solver_options_);
  return TrackingStep(state, std::move(prep), &solution);
}

Eigen::VectorXd MpcController::PlanIncrements(const MpcPreparation& prep) const {
  const PlannedInputs& walk = prep.walk;
  Eigen::VectorXd z_plan(2 * control_horizon_);
  for (int i = 0; i < control_horizon_; ++i) {
    z_plan(2 * i) = walk.amplitude(i) - (i == 0 ? prep.previous_amplitude : walk.amplitude(i - 1));
    z_plan(2 * i + 1) = walk.position(i) - (i == 0 ? prep.position_m : walk.position(i - 1));
  }
  return z_plan;
}

CondensedPrediction MpcController::Predict(const MpcPreparation& prep, const Eigen::VectorXd& gain,
                                           const SourceInput& linearised_about) const {
  const LinearCureModel linear = ModelOf(prep).Linearise(prep.monomer, gain, linearised_about);
  return Condense(linear, prep.monomer, SourceInput(prep.previous_amplitude, prep.position_m),
                  prediction_horizon_, control_horizon_);
}

CondensedPrediction MpcController::PredictAboutThePlan(const MpcPreparation& prep) const {
  // The plan's input in the middle of the control horizon, its power floored so that the
  // position channel of B stays alive (docs/mpc.md section 3, the pitfall).
  const int mid = (control_horizon_ - 1) / 2;
  const SourceInput u0(std::max(prep.walk.amplitude(mid), config_.power_floor * amplitude_max_),
                       prep.walk.position(mid));
  // The gain on the footprint at U0 only, the cells the linearisation reads it on.
  Eigen::VectorXd gain = Eigen::VectorXd::Zero(num_cells_);
  BleachedSourceGainOn(ModelOf(prep).source().Footprint(u0(kPosition)), prep.absorption, prep.dose,
                       bleach_rate_, gain);
  return Predict(prep, gain, u0);
}

Eigen::VectorXd MpcController::NeedCorrection(const MpcPreparation& prep,
                                              const std::vector<Eigen::Index>& cells) const {
  const auto f = static_cast<Eigen::Index>(cells.size());
  Eigen::VectorXd correction(f);
  for (Eigen::Index r = 0; r < f; ++r) {
    const Eigen::Index j = cells[static_cast<std::size_t>(r)];
    if (panel_) {
      correction(r) = prep.correction(j);
      continue;
    }
    correction(r) = 1.0;
    if (x_(j) < x_start_ || x_(j) > x_end_) continue;
    const double delivered = prep.plan.delivered(j);
    if (delivered > 1e-12) {
      correction(r) = std::clamp(1.0 + config_.need_correction * (prep.need(j) / delivered - 1.0),
                                 0.0, kCorrectionMax);
    } else if (prep.need(j) > 0.0) {
      correction(r) = 1.0 + config_.need_correction * (kCorrectionMax - 1.0);
    }
  }
  return correction;
}

MpcQpSpec MpcController::CommonSpec() const {
  const double u_max = amplitude_max_;
  const double dx_max = velocity_max_ * control_dt_;
  MpcQpSpec spec;
  spec.increment_weight = Eigen::Vector2d(config_.power_increment_weight / (u_max * u_max),
                                          config_.position_increment_weight / (dx_max * dx_max));
  spec.input_lower = SourceInput(0.0, x_start_);
  spec.input_upper = SourceInput(u_max, x_end_);
  spec.increment_lower = SourceInput(-u_max, velocity_min_ * control_dt_);
  spec.increment_upper = SourceInput(u_max, dx_max);
  return spec;
}

MpcQpSpec MpcController::TrackingSpec(const MpcPreparation& prep,
                                      const CondensedPrediction& prediction,
                                      const Eigen::VectorXd& z_plan) const {
  const int hp = prediction_horizon_;
  const std::vector<Eigen::Index>& rows = prediction.rows;
  const auto f = static_cast<Eigen::Index>(rows.size());
  const Eigen::VectorXd& monomer = prep.monomer;
  const Eigen::VectorXd correction = NeedCorrection(prep, rows);
  MpcQpSpec spec = CommonSpec();
  // On the footprint (the spec's rows): the prediction along the plan, m + c (prediction - m).
  spec.reference.resize(f, hp);
  Eigen::VectorXd along_plan(f);
  for (int i = 0; i < hp; ++i) {
    prediction.SensitivityTimes(i, z_plan, along_plan);
    for (Eigen::Index r = 0; r < f; ++r) {
      const Eigen::Index j = rows[static_cast<std::size_t>(r)];
      const double predicted = prediction.free_response(j, i) + along_plan(r);
      spec.reference(r, i) = monomer(j) + correction(r) * (predicted - monomer(j));
    }
  }
  // q on the footprint's cells in the scanned area (a panel's: in it across too), times
  // `under_cure_weight` behind the source where c_j > 1; "behind" in the pass's local coordinate.
  spec.state_weight.resize(f, hp);
  const Eigen::Index nx = x_.size();
  const Eigen::VectorXd& xi = ModelOf(prep).source().cell_centres();
  for (Eigen::Index r = 0; r < f; ++r) {
    const Eigen::Index j = rows[static_cast<std::size_t>(r)];
    const double x = x_(j % nx);
    bool scanned = x >= x_start_ && x <= x_end_;
    if (panel_) {
      const double y = y_(j / nx);
      scanned = scanned && y >= y_first_ - 1e-9 && y <= y_last_ + 1e-9;
    }
    double q = 0.0;
    if (scanned) {
      q = config_.state_weight;
      if (xi(j) < prep.position_m && correction(r) > 1.0) q *= config_.under_cure_weight;
    }
    spec.state_weight.row(r).setConstant(q);
  }
  return spec;
}

void MpcController::AddPlanTerms(const MpcPreparation& prep, const Eigen::VectorXd& z_plan,
                                 QpProblem& qp) const {
  const double dx_max = velocity_max_ * control_dt_;
  const Eigen::Vector2d r = CommonSpec().increment_weight;
  for (int l = 0; l < control_horizon_; ++l) {
    // R on the deviation from the plan's increments (z - z_plan)' R (z - z_plan) ...
    qp.gradient(2 * l) -= 2.0 * r(0) * z_plan(2 * l);
    qp.gradient(2 * l + 1) -= 2.0 * r(1) * z_plan(2 * l + 1);
    qp.constant +=
        r(0) * z_plan(2 * l) * z_plan(2 * l) + r(1) * z_plan(2 * l + 1) * z_plan(2 * l + 1);
    // ... the progress reward -c_p x_a(k+H_u-1) / dx_max (x_a(k+H_u-1) = x_a(k-1) + sum dx) ...
    qp.gradient(2 * l + 1) -= config_.progress_reward / dx_max;
    // ... and the power slew at the planned amplitude (exact at l = 0).
    const double u_before = l == 0 ? prep.previous_amplitude : prep.walk.amplitude(l - 1);
    qp.lower(2 * l) = std::max(qp.lower(2 * l), planner_.SlewDown(u_before) - u_before);
    qp.upper(2 * l) = std::min(qp.upper(2 * l), planner_.SlewUp(u_before) - u_before);
    qp.lower(2 * l) = std::min(qp.lower(2 * l), qp.upper(2 * l));
  }
}

MpcStep MpcController::TrackingStep(const MpcState& state, MpcPreparation prep,
                                    const QpSolution* solution) const {
  MpcStep step;
  // The state's scalars and a strip's (empty) correction; its plan and dose, a panel's correction
  // and, after a QP, the warm start are this step's, moved in below rather than copied first.
  if (!panel_) step.state.correction = state.correction;
  step.state.pass = state.pass;
  step.state.steps_since_fit = state.steps_since_fit;
  step.state.at_end = state.at_end;
  step.state.x_m = state.x_m;
  step.state.y_m = state.y_m;
  if (solution == nullptr) {
    step.input = PlannedInput(prep);
    step.state.warm_start = state.warm_start;
  } else {
    step.report = Report(*solution);
    step.input = solution->converged
                     ? Guard(prep, prep.previous_amplitude + solution->z(0), solution->z(1))
                     : PlannedInput(prep);
    step.state.warm_start = ShiftIncrements(solution->z);
  }
  // The plan as the next step will find it: the part of the dwells this step delivers is spent.
  const double delivered_now =
      AmplitudeFromPower(step.input.power_w, distance_, photon_energy_) * control_dt_;
  if (panel_) {
    const Eigen::Index stride = raster_->num_grid_segments() + 2;
    const Eigen::Index o = stride * prep.pass;
    if (prep.at_end) {
      prep.raster_packed(o + stride - 1) = std::max(0.0, prep.plan.end_dwell - delivered_now);
    } else {
      prep.raster_packed(o) = prep.walk.start_dwell_left(0);
    }
    step.state.plan = std::move(prep.raster_packed);
    step.state.correction = std::move(prep.correction);
    step.state.dose = std::move(prep.dose);
    step.state.pass = prep.pass;
    step.state.at_end = prep.at_end;
    step.state.steps_since_fit = prep.refitted ? 0 : state.steps_since_fit + 1;
    step.state.x_m = prep.source_x_m;
    step.state.y_m = prep.source_y_m;
    return step;
  }
  if (prep.at_end) {
    prep.plan.packed(prep.plan.packed.size() - 1) =
        std::max(0.0, prep.plan.end_dwell - delivered_now);
  } else {
    prep.plan.packed(0) = prep.walk.start_dwell_left(0);
  }
  step.state.plan = std::move(prep.plan.packed);
  step.state.dose = std::move(prep.dose);
  return step;
}

MpcStep MpcController::ComputePaper(const MpcState& state, MpcPreparation prep) const {
  const Eigen::Index n = x_.size();
  const int hu = control_horizon_;
  const double u_max = amplitude_max_;
  const double u_prev = prep.previous_amplitude;

  // The paper's source model neglects bleaching (u ~ sqrt(I)); linearised about U(k-1).
  const CondensedPrediction prediction =
      Predict(prep, SourceGain(prep.absorption, Eigen::VectorXd::Ones(n)),
              SourceInput(u_prev, prep.position_m));
  const auto f = static_cast<Eigen::Index>(prediction.rows.size());
  MpcQpSpec spec = CommonSpec();
  spec.reference = Eigen::MatrixXd::Constant(f, prediction_horizon_, target_monomer_);
  spec.state_weight = Eigen::MatrixXd::Constant(f, prediction_horizon_, config_.state_weight);
  QpProblem qp = BuildMpcQp(prediction, spec);
  qp.lower(0) = std::max(qp.lower(0), planner_.SlewDown(u_prev) - u_prev);
  qp.upper(0) = std::min(qp.upper(0), planner_.SlewUp(u_prev) - u_prev);
  const double band = u_max * (1.0 - std::sqrt(1.0 - power_slew_));  // tightest slew step in u_m
  for (int l = 1; l < hu; ++l) {
    qp.lower(2 * l) = std::max(qp.lower(2 * l), -band);
    qp.upper(2 * l) = std::min(qp.upper(2 * l), band);
  }
  const Eigen::VectorXd warm =
      state.warm_start.size() == 2 * hu ? state.warm_start : Eigen::VectorXd::Zero(2 * hu);
  const QpSolution solution = SolveQp(qp, warm, solver_options_);

  MpcStep step;
  step.report = Report(solution);
  step.state = state;
  step.state.dose = std::move(prep.dose);
  step.state.warm_start = ShiftIncrements(solution.z);
  if (solution.converged) {
    const double u = std::clamp(u_prev + solution.z(0), 0.0, u_max);
    step.input = {PowerFromAmplitude(u, distance_, photon_energy_),
                  std::clamp(solution.z(1) / control_dt_, velocity_min_, velocity_max_)};
  } else {
    step.input = prep.previous_input;
  }
  if (prep.at_end) step.input = {0.0, 0.0};  // "stops there and the intensity is reduced to zero"
  return step;
}

}  // namespace curesim::control
