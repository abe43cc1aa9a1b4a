#pragma once
// What a controller's step gives back: the input it commands, its own memory for the next step
// (typed by the controller: the MPC's dose, plan and warm start) and the report of its solve.

#include "curesim/signals/actuator_input.hpp"
#include "curesim/signals/control_step.hpp"

namespace curesim::control {

template <class State>
struct ControlStep {
  signals::ActuatorInput input;
  State state;
  signals::SolveReport report;
};

}  // namespace curesim::control
