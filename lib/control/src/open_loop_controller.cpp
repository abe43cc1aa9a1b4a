// Open-loop scan: constant or scheduled velocity and power, power off at x_end.
#include "curesim/control/open_loop_controller.hpp"

#include "curesim/plant/grid.hpp"
#include "curesim/plant/physics.hpp"

namespace curesim::control {

OpenLoopController::OpenLoopController(const config::Scenario& scenario)
    : velocity_(scenario.controller.velocity),
      power_(scenario.controller.power),
      schedule_(scenario.controller.schedule) {}

ControlStep<OpenLoopState> OpenLoopController::Compute(
    const OpenLoopState&, const signals::Estimate&, const signals::ControlContext& context) const {
  ControlStep<OpenLoopState> step;
  if (context.at_pass_end) {
    step.input = {0.0, 0.0};
  } else if (schedule_.t.empty()) {
    step.input = {power_, velocity_};
  } else {
    step.input = {
        plant::InterpolatePiecewiseLinear(schedule_.t, schedule_.power, context.time_s),
        plant::InterpolatePiecewiseLinear(schedule_.t, schedule_.velocity, context.time_s)};
  }
  return step;
}

}  // namespace curesim::control
