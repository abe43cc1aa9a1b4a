#pragma once
// What a controller is told at each control step besides the estimate, and the outcome of its
// solve: data, recorded per step, never an exception.

#include <limits>

#include "curesim/signals/actuator_input.hpp"

namespace curesim::signals {

struct ControlContext {
  double time_s = 0.0;
  double source_position_m = 0.0;
  ActuatorInput previous_input;  // as applied over the interval that just ended (after the limits)
};

struct SolveReport {
  int status = 0;  // 0 ok / not applicable; solver-specific codes otherwise
  int iterations = 0;
  double cost = std::numeric_limits<double>::quiet_NaN();
  bool fallback = false;  // the safe input was held because the solve failed
};

}  // namespace curesim::signals
