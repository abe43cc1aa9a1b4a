// The two-rate closed loop: measure, estimate, control, hold, record.
#include "curesim/sim/closed_loop.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

#include "curesim/sim/actuator_limits.hpp"
#include "curesim/sim/gaussian_noise.hpp"

namespace curesim::sim {
namespace {

// Index of the first non-finite entry, or -1.
Eigen::Index FirstNonFinite(const Eigen::VectorXd& v) {
  for (Eigen::Index j = 0; j < v.size(); ++j) {
    if (!std::isfinite(v[j])) return j;
  }
  return -1;
}

void RequireFinite(const Eigen::VectorXd& v, const char* what, double time_s,
                   const Eigen::VectorXd& x) {
  const Eigen::Index j = FirstNonFinite(v);
  if (j < 0) return;
  std::ostringstream msg;
  msg << "non-finite " << what << " at t = " << time_s << " s, cell " << j << " (x = " << x[j]
      << " m)";
  throw NumericalError(msg.str());
}

void RequireFinite(const plant::ActuatorInput& input, double time_s) {
  if (std::isfinite(input.power_w) && std::isfinite(input.velocity_mps)) return;
  std::ostringstream msg;
  msg << "non-finite controller output at t = " << time_s << " s (power " << input.power_w
      << " W, velocity " << input.velocity_mps << " m/s)";
  throw NumericalError(msg.str());
}

}  // namespace

std::string ToString(EndReason reason) {
  switch (reason) {
    case EndReason::kReachedEnd: return "reached x_end";
    case EndReason::kTimeLimit: return "time limit t_end";
    case EndReason::kStopped: return "stopped";
  }
  return "unknown";
}

RunOutcome RunClosedLoop(const config::Scenario& scenario, const LoopBlocks& blocks,
                         RunObserver& observer, const std::atomic<bool>* stop) {
  const double control_dt = scenario.time.control_dt;
  const int substeps = static_cast<int>(std::lround(control_dt / scenario.time.plant_dt));
  const double plant_dt = control_dt / substeps;
  const int last_step = static_cast<int>(std::floor(scenario.time.t_end / control_dt + 1e-9));
  const ActuatorLimits limits(scenario);
  const Eigen::VectorXd& x = blocks.plant.cell_centres();
  const Eigen::VectorXd& true_absorption = blocks.plant.absorption();

  GaussianNoise noise(static_cast<std::uint64_t>(scenario.seed));
  plant::PlantState state = blocks.plant.Initial();
  plant::ActuatorInput applied;  // at rest, power off
  EstimatorState estimator_state;
  ControllerState controller_state = blocks.controller.Initial();

  for (int k = 0;; ++k) {
    const double t = k * control_dt;
    Measurement frame{t, state.source_position_m, applied, blocks.camera.Measure(state, noise),
                      &state, &true_absorption};
    estimator_state = k == 0 ? blocks.estimator.Initial(frame)
                             : blocks.estimator.Update(estimator_state, frame);
    RequireFinite(estimator_state.estimate.monomer, "monomer estimate", t, x);
    RequireFinite(estimator_state.estimate.absorption, "absorption estimate", t, x);

    controller_state.previous_input = applied;
    const auto started = std::chrono::steady_clock::now();
    ControllerStep decision = blocks.controller.Compute(
        controller_state, estimator_state.estimate, {t, state.source_position_m});
    const double solve_time_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    RequireFinite(decision.input, t);

    const plant::ActuatorInput command = limits.Saturate(decision.input, applied,
                                                         state.source_position_m);
    const bool finished = limits.Finished(command, state.source_position_m);
    const bool out_of_time = k >= last_step;
    const bool stopped = stop != nullptr && stop->load();
    const bool last = finished || out_of_time || stopped;
    // The last record shows the lamp as it is left: off and at rest.
    const plant::ActuatorInput recorded = last ? plant::ActuatorInput{} : command;

    const Eigen::VectorXd cure = blocks.plant.Cure(state);
    observer.OnStep({t, state, cure, frame, estimator_state.estimate, recorded, decision.report,
                     solve_time_s});
    if (last) {
      const EndReason reason = finished      ? EndReason::kReachedEnd
                               : stopped     ? EndReason::kStopped
                                             : EndReason::kTimeLimit;
      return {reason, state, k + 1};
    }

    for (int s = 0; s < substeps; ++s) state = blocks.plant.Step(state, command, plant_dt);
    state.time_s = (k + 1) * control_dt;
    RequireFinite(state.monomer, "monomer", state.time_s, x);
    RequireFinite(state.temperature, "temperature", state.time_s, x);
    applied = command;
    controller_state = decision.state;
  }
}

}  // namespace curesim::sim
