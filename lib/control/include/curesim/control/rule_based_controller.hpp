#pragma once
// `controller.type: rule_based`: coordinated rules on the estimate, after the rule-based
// coordination of Zeng & Ayalew (J. Process Control 20, 2010): the lamp slows, or dwells, while
// the cell under it still needs more exposure than a pass at full power and speed would give, and
// runs at full speed with the power turned down when it needs less (docs/rule-based.md).
//
//
// Per control step, with the source at p, the estimate (m_k, eta_k) of each cell k, the model's
// kinetic factor kappa < 0, its photon energy E_ph and source height d0, and the set point alpha*:
//
//   need   N_k = ln(m_k / (1 - alpha*)) / (|kappa| sqrt(eta_k) exp(-a D_k))
//                                      the unbleached exposure cell k still needs (0 once at the
//                                      set point), at its dose D_k (DoseTracker) and bleach rate a
//   pass   E(P, v) = sqrt(pi P / E_ph) / v                         what a whole pass gives, eta = 1
//   share  F(delta) = (pi/2 + atan(delta / d0)) / pi               of its pass a cell delta ahead
//                                                                 of the source still gets
//   wanted E*  = max N_k / F(x_k - p) over the cells in [p - lookbehind, p + lookahead] (and in
//                the scan range)
//   power  P   = min(P_max min(1, (E* / E(P_max, v_max))^2), previous power + slew)
//   speed  v   = clamp(sqrt(pi P / E_ph) / E*, v_min, v_max)   (v_max with the lamp off when
//                E* = 0; at rest while the power is still 0)
//
// so that the pass delivers E*: at full speed with the power turned down, or at full power slowed
// down, dwelling when a cell under or behind the source is far short. The cells behind carry the
// feedback: their estimate says what the pass so far has not given them (bleaching, conduction and
// the kernel's tails, which the rule leaves out). At x_end the source dwells while the cell under
// it needs more than the ramp-down of the power and one frame (the estimate's lag) give; then the
// power ramps down.

#include <Eigen/Dense>

#include "curesim/config/scenario.hpp"
#include "curesim/control/control_step.hpp"
#include "curesim/control/dose_tracker.hpp"
#include "curesim/signals/estimate.hpp"

namespace curesim::control {

// The rules' memory: the dose each cell has received (DoseTracker), for its bleaching.
struct RuleBasedState {
  Eigen::VectorXd dose;
};

class RuleBasedController {
 public:
  explicit RuleBasedController(const config::Scenario& scenario);

  RuleBasedState Initial() const { return {}; }
  ControlStep<RuleBasedState> Compute(const RuleBasedState& state,
                                      const signals::Estimate& estimate,
                                      const signals::ControlContext& context) const;

  // E(P, v): the exposure a whole pass at `power_w` and `velocity_mps` gives a cell of unit
  // absorption, without bleaching [sqrt(einstein/m^2/s) s].
  double PassExposure(double power_w, double velocity_mps) const;
  // N_j: the unbleached exposure cell j still needs to reach the set point, at its dose `dose`.
  double Need(const signals::Estimate& estimate, const Eigen::VectorXd& dose, Eigen::Index j) const;

 private:
  Eigen::Index CellAt(double position_m) const;
  // E_req: the pass that gives every cell from the source to `lookahead` ahead what it needs.
  double RequiredPass(const signals::Estimate& estimate, const Eigen::VectorXd& dose,
                      double position_m) const;
  // What the cell under a source at rest gets over one step at `power_w`, and while the power
  // ramps down from `power_w` by the slew limit.
  double RestExposure(double power_w) const;
  double RampDownExposure(double power_w) const;

  Eigen::VectorXd x_;
  double kappa_;          // < 0
  double bleach_rate_;    // a
  double photon_energy_;  // J/einstein
  double distance_;       // d0
  double power_max_, power_slew_w_;
  double velocity_min_, velocity_max_;
  double x_start_, x_end_;
  double setpoint_;
  double control_dt_;
  double cell_width_;
  config::RuleBasedConfig config_;
  DoseTracker dose_tracker_;
};

}  // namespace curesim::control
