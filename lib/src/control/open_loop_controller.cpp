// Open-loop scan: constant or scheduled velocity and power, power off at x_end.
#include "curesim/control/open_loop_controller.hpp"

#include <algorithm>

#include "curesim/sim/actuator_limits.hpp"

namespace curesim::control {

double InterpolateSchedule(const std::vector<double>& t, const std::vector<double>& values,
                           double t_s) {
  if (t_s <= t.front()) return values.front();
  if (t_s >= t.back()) return values.back();
  const auto hi = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), t_s) - t.begin());
  const std::size_t lo = hi - 1;
  const double s = (t_s - t[lo]) / (t[hi] - t[lo]);
  return values[lo] + s * (values[hi] - values[lo]);
}

OpenLoopController::OpenLoopController(const config::Scenario& scenario)
    : velocity_(scenario.controller.velocity),
      power_(scenario.controller.power),
      schedule_(scenario.controller.schedule),
      x_end_(scenario.actuator.x_end) {}

sim::ControllerState OpenLoopController::Initial() const { return {}; }

sim::ControllerStep OpenLoopController::Compute(const sim::ControllerState& state,
                                                const sim::Estimate&,
                                                const sim::ControlContext& context) const {
  sim::ControllerStep step;
  step.state = state;
  if (context.source_position_m >= x_end_ - sim::kArrivalTolerance_m) {
    step.input = {0.0, 0.0};
  } else if (schedule_.t.empty()) {
    step.input = {power_, velocity_};
  } else {
    step.input = {InterpolateSchedule(schedule_.t, schedule_.power, context.time_s),
                  InterpolateSchedule(schedule_.t, schedule_.velocity, context.time_s)};
  }
  return step;
}

}  // namespace curesim::control
