#pragma once
// The closed loop at two rates (paper, Simulation Results): every control period the camera takes a
// frame, the estimator updates, the controller computes an input, the actuator limits saturate it,
// observers record; then the plant advances control_dt / plant_dt steps with the input held.
// The run ends when the source is at x_end with its power off, or at t_end.

#include <atomic>
#include <cstdint>
#include <string>

#include "curesim/config/scenario.hpp"
#include "curesim/loop/blocks.hpp"
#include "curesim/loop/run_history.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "curesim/plant/ir_camera.hpp"

namespace curesim::loop {

enum class EndReason { kReachedEnd, kTimeLimit, kStopped };
std::string ToString(EndReason reason);

struct RunOutcome {
  EndReason reason;
  plant::PlantState final_state;
  std::int64_t control_steps;   // records made
  std::int64_t fallback_steps;  // of them, steps whose controller held its safe input (fallback)
};

struct LoopBlocks {
  const plant::CuringPlant& plant;
  const plant::IrCamera& camera;
  const Estimator& estimator;
  const Controller& controller;
};

// Runs the scenario; throws common::NumericalError when the plant state, the estimate or the
// controller output becomes non-finite. `stop`, when given and set (SIGTERM), ends the run after
// the current step.
RunOutcome RunClosedLoop(const config::Scenario& scenario, const LoopBlocks& blocks,
                         RunObserver& observer, const std::atomic<bool>* stop = nullptr);

}  // namespace curesim::loop
