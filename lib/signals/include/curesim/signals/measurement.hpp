#pragma once
// One camera frame and what is known of the actuator when it was taken: all a real estimator
// works from.

#include <Eigen/Dense>

#include "curesim/signals/actuator_input.hpp"

namespace curesim::signals {

struct Measurement {
  double time_s = 0.0;
  double source_position_m = 0.0;
  ActuatorInput last_input;     // input applied over the interval that just ended
  Eigen::VectorXd temperature;  // K per cell
};

}  // namespace curesim::signals
