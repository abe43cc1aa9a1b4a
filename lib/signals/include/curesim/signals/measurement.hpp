#pragma once
// One camera frame and what is known of the actuator when it was taken: all a real estimator
// works from.

#include <Eigen/Dense>

#include "curesim/signals/actuator_input.hpp"

namespace curesim::signals {

struct Measurement {
  double time_s = 0.0;
  double source_position_m = 0.0;    // x_a
  ActuatorInput last_input;          // input applied over the interval that just ended
  Eigen::VectorXd temperature;       // K per cell, row-major over (y, x) on a panel
  double source_position_y_m = 0.0;  // y_a (the panel's centre line on a strip)
};

}  // namespace curesim::signals
