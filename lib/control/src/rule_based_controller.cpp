// The coordinated rule-based controller (see the header for the rules).
#include "curesim/control/rule_based_controller.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "curesim/control/triangular_source.hpp"
#include "curesim/plant/grid.hpp"
#include "curesim/plant/physics.hpp"

namespace curesim::control {
namespace {

constexpr double kAbsorptionFloor = 1e-3;  // below the estimator's own bounds

}  // namespace

RuleBasedController::RuleBasedController(const config::Scenario& s)
    : x_(plant::CellCentres(s.target.length, s.target.cells)),
      kappa_(plant::KineticFactor(s.material)),
      bleach_rate_(plant::BleachRate(s.material)),
      photon_energy_(plant::PhotonEnergyPerMole(s.source.wavelength)),
      distance_(s.source.distance),
      power_max_(s.source.power_max),
      power_slew_w_(s.actuator.power_slew_max * s.source.power_max),
      velocity_min_(s.actuator.velocity_min),
      velocity_max_(s.actuator.velocity_max),
      x_start_(s.actuator.x_start),
      x_end_(s.actuator.x_end),
      setpoint_(s.setpoint.cure),
      control_dt_(s.time.control_dt),
      cell_width_(s.target.length / s.target.cells),
      config_(s.controller.rule_based),
      dose_tracker_(s) {}

double RuleBasedController::PassExposure(double power_w, double velocity_mps) const {
  return std::sqrt(std::numbers::pi * power_w / photon_energy_) / velocity_mps;
}

double RuleBasedController::Need(const signals::Estimate& estimate, const Eigen::VectorXd& dose,
                                 Eigen::Index j) const {
  const double target = 1.0 - setpoint_;
  const double m = estimate.monomer[j];
  if (!(m > target)) return 0.0;
  return std::log(m / target) /
         (-kappa_ * std::sqrt(std::max(kAbsorptionFloor, estimate.absorption[j])) *
          std::exp(-bleach_rate_ * dose[j]));
}

Eigen::Index RuleBasedController::CellAt(double position_m) const {
  const auto above = std::lower_bound(x_.begin(), x_.end(), position_m);
  Eigen::Index j = std::distance(x_.begin(), above);
  if (j >= x_.size()) return x_.size() - 1;
  if (j > 0 && position_m - x_[j - 1] < x_[j] - position_m) --j;
  return j;
}

double RuleBasedController::RequiredPass(const signals::Estimate& estimate,
                                         const Eigen::VectorXd& dose, double p) const {
  // Every cell from lookbehind behind the source to lookahead ahead of it, within the scan: a cell
  // delta ahead (negative: behind) still gets the share F(delta) = (pi/2 + atan(delta / d0)) / pi
  // of its pass, so the pass must give N_k / F(delta_k).
  double required = 0.0;
  const double from = std::max(x_start_, p - config_.lookbehind);
  for (Eigen::Index k = CellAt(from); k < x_.size() && x_[k] <= p + config_.lookahead; ++k) {
    if (x_[k] < from - 0.5 * cell_width_) continue;
    const double share =
        (0.5 * std::numbers::pi + std::atan((x_[k] - p) / distance_)) / std::numbers::pi;
    required = std::max(required, Need(estimate, dose, k) / share);
  }
  return required;
}

double RuleBasedController::RestExposure(double power_w) const {
  return AmplitudeFromPower(power_w, distance_, photon_energy_) * control_dt_;
}

double RuleBasedController::RampDownExposure(double power_w) const {
  double exposure = 0.0;
  for (double p = power_w - power_slew_w_; p > 0.0; p -= power_slew_w_) exposure += RestExposure(p);
  return exposure;
}

ControlStep<RuleBasedState> RuleBasedController::Compute(
    const RuleBasedState& state, const signals::Estimate& estimate,
    const signals::ControlContext& context) const {
  ControlStep<RuleBasedState> step;
  step.state = state;
  const Eigen::Index n = x_.size();
  if (estimate.monomer.size() != n || estimate.absorption.size() != n ||
      !estimate.monomer.allFinite() || !estimate.absorption.allFinite()) {
    step.input = context.previous_input;
    step.report.status = signals::SolveReport::kInvalidEstimate;
    step.report.fallback = true;
    return step;
  }
  const double p = context.source_position_m;
  if (step.state.dose.size() != n) step.state.dose = Eigen::VectorXd::Zero(n);
  dose_tracker_.Add(step.state.dose, context.previous_input, p, estimate.absorption.cwiseMax(0.0));
  const Eigen::VectorXd& dose = step.state.dose;
  const double available = std::min(power_max_, context.previous_input.power_w + power_slew_w_);
  if (p >= x_end_ - plant::kArrivalTolerance_m) {
    // Dwell at the end while the cell under the source needs more than the ramp-down and the
    // frame the estimate lags behind give.
    const double power_now = context.previous_input.power_w;
    const double need = Need(estimate, dose, CellAt(p));
    const bool more = need > RampDownExposure(power_now) + RestExposure(power_now);
    step.input = {more ? available : std::max(0.0, context.previous_input.power_w - power_slew_w_),
                  0.0};
    return step;
  }
  const double pass = RequiredPass(estimate, dose, p);
  if (!(pass > 0.0)) {
    step.input = {0.0, velocity_max_};
    return step;
  }
  const double ratio = pass / PassExposure(power_max_, velocity_max_);
  const double power = std::min(power_max_ * std::min(1.0, ratio * ratio), available);
  const double velocity = power > 0.0 ? PassExposure(power, 1.0) / pass : 0.0;
  step.input = {power, std::clamp(velocity, velocity_min_, velocity_max_)};
  return step;
}

}  // namespace curesim::control
