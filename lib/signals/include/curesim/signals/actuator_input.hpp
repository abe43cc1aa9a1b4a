#pragma once
// The actuator's input over one interval: the lamp's radiant power phi and the robot's velocity
// along the strip. What the controller commands, the limits saturate and the plant integrates.

namespace curesim::signals {

struct ActuatorInput {
  double power_w = 0.0;
  double velocity_mps = 0.0;
};

}  // namespace curesim::signals
