#pragma once
// `controller.type: open_loop`: the way a line is run today, without feedback. The source scans at
// a constant velocity and power (or follows a piecewise-linear schedule in time) until it reaches
// x_end, where its power goes off. The actuator limits (power slew, velocity bounds) still apply.

#include "curesim/config/scenario.hpp"
#include "curesim/control/control_step.hpp"
#include "curesim/signals/estimate.hpp"

namespace curesim::control {

// The open loop keeps no memory between steps.
struct OpenLoopState {};

class OpenLoopController {
 public:
  explicit OpenLoopController(const config::Scenario& scenario);

  OpenLoopState Initial() const { return {}; }
  ControlStep<OpenLoopState> Compute(const OpenLoopState& state, const signals::Estimate& estimate,
                                     const signals::ControlContext& context) const;

 private:
  double velocity_;
  double power_;
  config::ScheduleConfig schedule_;
  double x_end_;
};

}  // namespace curesim::control
