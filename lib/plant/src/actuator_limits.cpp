// Saturation of commands to the actuator's physical limits.
#include "curesim/plant/actuator_limits.hpp"

#include <algorithm>

namespace curesim::plant {

ActuatorLimits::ActuatorLimits(const config::Scenario& s)
    : power_max_(s.source.power_max),
      power_step_max_(s.actuator.power_slew_max * s.source.power_max),
      velocity_min_(s.actuator.velocity_min),
      velocity_max_(s.actuator.velocity_max),
      x_end_(s.actuator.x_end),
      control_dt_(s.time.control_dt) {}

signals::ActuatorInput ActuatorLimits::Saturate(const signals::ActuatorInput& command,
                                                const signals::ActuatorInput& previous,
                                                double source_position_m) const {
  signals::ActuatorInput out;
  out.power_w = std::clamp(command.power_w, previous.power_w - power_step_max_,
                           previous.power_w + power_step_max_);
  out.power_w = std::clamp(out.power_w, 0.0, power_max_);
  const double to_end = std::max(0.0, (x_end_ - source_position_m) / control_dt_);
  out.velocity_mps = std::clamp(command.velocity_mps, velocity_min_, velocity_max_);
  out.velocity_mps = std::min(out.velocity_mps, to_end);
  return out;
}

bool ActuatorLimits::Finished(const signals::ActuatorInput& applied,
                              double source_position_m) const {
  return applied.power_w == 0.0 && source_position_m >= x_end_ - kArrivalTolerance_m;
}

}  // namespace curesim::plant
