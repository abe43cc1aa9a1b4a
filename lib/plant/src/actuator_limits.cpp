// Saturation of commands to the actuator's physical limits.
#include "curesim/plant/actuator_limits.hpp"

#include <algorithm>

namespace curesim::plant {

ActuatorLimits::ActuatorLimits(const config::Scenario& s)
    : path_(s),
      power_max_(s.source.power_max),
      power_step_max_(s.actuator.power_slew_max * s.source.power_max),
      velocity_min_(s.actuator.velocity_min),
      velocity_max_(s.actuator.velocity_max),
      control_dt_(s.time.control_dt) {}

signals::ActuatorInput ActuatorLimits::Saturate(const signals::ActuatorInput& command,
                                                const signals::ActuatorInput& previous,
                                                double source_position_m,
                                                const PathProgress& progress) const {
  const auto slew = [&](double power_w) {
    const double limited =
        std::clamp(power_w, previous.power_w - power_step_max_, previous.power_w + power_step_max_);
    return std::clamp(limited, 0.0, power_max_);
  };
  signals::ActuatorInput out;
  out.power_w = slew(command.power_w);
  const bool turning =
      progress.turning || path_.TurnBegins(source_position_m, progress, out.power_w);
  const double to_end =
      std::max(0.0, path_.RemainingInSegment(source_position_m, progress) / control_dt_);
  if (turning) {
    out.power_w = slew(path_.turn_power());
    out.velocity_mps = std::min(path_.turn_speed(), to_end);
    return out;
  }
  out.velocity_mps = std::clamp(command.velocity_mps, velocity_min_, velocity_max_);
  out.velocity_mps = std::min(out.velocity_mps, to_end);
  return out;
}

bool ActuatorLimits::Finished(const signals::ActuatorInput& applied, double source_position_m,
                              const PathProgress& progress) const {
  return path_.Finished(source_position_m, progress, applied.power_w);
}

}  // namespace curesim::plant
