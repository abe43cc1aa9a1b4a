#pragma once
// `controller.type: open_loop`: the way a line is run today, without feedback. The source scans at
// a constant velocity and power (or follows a piecewise-linear schedule in time) until it reaches
// x_end, where its power goes off. The actuator limits (power slew, velocity bounds) still apply.

#include "curesim/config/scenario.hpp"
#include "curesim/sim/blocks.hpp"

namespace curesim::control {

class OpenLoopController : public sim::Controller {
 public:
  explicit OpenLoopController(const config::Scenario& scenario);

  sim::ControllerState Initial() const override;
  sim::ControllerStep Compute(const sim::ControllerState& state, const sim::Estimate& estimate,
                              const sim::ControlContext& context) const override;

 private:
  double velocity_;
  double power_;
  config::ScheduleConfig schedule_;
  double x_end_;
};

}  // namespace curesim::control
