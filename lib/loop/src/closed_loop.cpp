// The two-rate closed loop: measure, estimate, control, hold, record.
#include "curesim/loop/closed_loop.hpp"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <utility>

#include "curesim/common/errors.hpp"
#include "curesim/common/gaussian_noise.hpp"
#include "curesim/plant/actuator_limits.hpp"
#include "curesim/plant/physics.hpp"

namespace curesim::loop {
namespace {

// Index of the first non-finite entry, or -1.
Eigen::Index FirstNonFinite(const Eigen::VectorXd& v) {
  for (Eigen::Index j = 0; j < v.size(); ++j) {
    if (!std::isfinite(v[j])) return j;
  }
  return -1;
}

void RequireFinite(const Eigen::VectorXd& v, const char* what, double time_s,
                   const plant::CuringPlant& plant) {
  const Eigen::Index j = FirstNonFinite(v);
  if (j < 0) return;
  const Eigen::VectorXd& x = plant.cell_centres();
  std::ostringstream msg;
  msg << "non-finite " << what << " at t = " << time_s << " s, cell " << j
      << " (x = " << x[j % x.size()] << " m";
  if (plant.row_centres().size() > 1) msg << ", y = " << plant.row_centres()[j / x.size()] << " m";
  msg << ")";
  throw common::NumericalError(msg.str());
}

void RequireFinite(const signals::ActuatorInput& input, double time_s) {
  if (std::isfinite(input.power_w) && std::isfinite(input.velocity_mps)) return;
  std::ostringstream msg;
  msg << "non-finite controller output at t = " << time_s << " s (power " << input.power_w
      << " W, velocity " << input.velocity_mps << " m/s)";
  throw common::NumericalError(msg.str());
}

}  // namespace

std::string ToString(EndReason reason) {
  switch (reason) {
    case EndReason::kReachedEnd:
      return "reached x_end";
    case EndReason::kTimeLimit:
      return "time limit t_end";
    case EndReason::kStopped:
      return "stopped";
  }
  return "unknown";
}

RunOutcome RunClosedLoop(const config::Scenario& scenario, const LoopBlocks& blocks,
                         RunObserver& observer, const std::atomic<bool>* stop) {
  const double control_dt = scenario.time.control_dt;
  // 64-bit counts: ValidateScenario bounds them by its budgets, and they cannot overflow even for
  // a scenario built in code that skipped it.
  const std::int64_t substeps = config::PlantSubsteps(scenario);
  const double plant_dt = control_dt / static_cast<double>(substeps);
  const std::int64_t last_step = config::LastControlStep(scenario);
  const plant::ActuatorLimits limits(scenario);
  const plant::RasterPath& path = blocks.plant.path();

  common::GaussianNoise noise(static_cast<std::uint64_t>(scenario.seed));
  plant::PlantState state = blocks.plant.Initial();
  plant::PlantState stepped = state;  // the plant steps into it, then the two swap
  signals::ActuatorInput applied;     // at rest, power off
  Estimator::Memory estimator_memory;
  Controller::Memory controller_memory = blocks.controller.Initial();

  std::int64_t fallback_steps = 0;
  for (std::int64_t k = 0;; ++k) {
    const double t = static_cast<double>(k) * control_dt;
    const signals::Measurement frame{t, state.source_position_m, applied,
                                     blocks.camera.Measure(state, noise), state.path.y_m};
    estimator_memory = k == 0 ? blocks.estimator.Initial({frame, state})
                              : blocks.estimator.Update(estimator_memory, {frame, state});
    const signals::Estimate& estimate = blocks.estimator.EstimateOf(estimator_memory);
    RequireFinite(estimate.monomer, "monomer estimate", t, blocks.plant);
    RequireFinite(estimate.absorption, "absorption estimate", t, blocks.plant);

    const signals::ControlContext context{t,
                                          state.source_position_m,
                                          applied,
                                          path.AtPassEnd(state.source_position_m, state.path),
                                          state.path.y_m,
                                          state.path.pass,
                                          state.path.turning};
    const auto started = std::chrono::steady_clock::now();
    Controller::Step decision = blocks.controller.Compute(controller_memory, estimate, context);
    const double solve_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    RequireFinite(decision.input, t);
    if (decision.report.fallback) ++fallback_steps;

    const signals::ActuatorInput command =
        limits.Saturate(decision.input, applied, state.source_position_m, state.path);
    const bool finished = limits.Finished(command, state.source_position_m, state.path);
    const bool out_of_time = k >= last_step;
    const bool stopped = stop != nullptr && stop->load();
    const bool last = finished || out_of_time || stopped;
    // The last record shows the lamp as it is left: off and at rest.
    const signals::ActuatorInput recorded = last ? signals::ActuatorInput{} : command;

    const Eigen::VectorXd cure = blocks.plant.Cure(state);
    observer.OnStep({t, state, cure, frame, estimate, recorded, decision.report, solve_time_s});
    if (last) {
      const EndReason reason = finished  ? EndReason::kReachedEnd
                               : stopped ? EndReason::kStopped
                                         : EndReason::kTimeLimit;
      return {reason, state, k + 1, fallback_steps};
    }

    for (std::int64_t s = 0; s < substeps; ++s) {
      blocks.plant.StepInto(state, command, plant_dt, stepped);
      std::swap(state, stepped);
    }
    state.time_s = static_cast<double>(k + 1) * control_dt;
    RequireFinite(state.monomer, "monomer", state.time_s, blocks.plant);
    RequireFinite(state.temperature, "temperature", state.time_s, blocks.plant);
    applied = command;
    controller_memory = std::move(decision.memory);
  }
}

}  // namespace curesim::loop
