#pragma once
// The closed loop at two rates (paper, Simulation Results): every control period the camera takes a
// frame, the estimator updates, the controller computes an input, the actuator limits saturate it,
// observers record; then the plant advances control_dt / plant_dt steps with the input held.
// The run ends when the source is at x_end with its power off, or at t_end.

#include <atomic>
#include <stdexcept>
#include <string>

#include "curesim/config/scenario.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "curesim/plant/ir_camera.hpp"
#include "curesim/sim/blocks.hpp"
#include "curesim/sim/run_history.hpp"

namespace curesim::sim {

// A non-finite plant state or estimate: the run failed (exit code 1). The message says where.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class EndReason { kReachedEnd, kTimeLimit, kStopped };
std::string ToString(EndReason reason);

struct RunOutcome {
  EndReason reason;
  plant::PlantState final_state;
  int control_steps;
};

struct LoopBlocks {
  const plant::CuringPlant& plant;
  const plant::IrCamera& camera;
  const Estimator& estimator;
  const Controller& controller;
};

// Runs the scenario. `stop`, when given and set (SIGTERM), ends the run after the current step.
RunOutcome RunClosedLoop(const config::Scenario& scenario, const LoopBlocks& blocks,
                         RunObserver& observer, const std::atomic<bool>* stop = nullptr);

}  // namespace curesim::sim
