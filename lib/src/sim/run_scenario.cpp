// Block factory and the run of one scenario.
#include "curesim/sim/run_scenario.hpp"

#include "curesim/control/mpc_controller.hpp"
#include "curesim/control/open_loop_controller.hpp"
#include "curesim/estimation/dekf_estimator.hpp"
#include "curesim/estimation/perfect_estimator.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "curesim/plant/ir_camera.hpp"

namespace curesim::sim {

std::unique_ptr<Estimator> MakeEstimator(const config::Scenario& scenario) {
  switch (scenario.estimator.type) {
    case config::EstimatorType::kPerfect:
      return std::make_unique<estimation::PerfectEstimator>();
    case config::EstimatorType::kDekf:
      return std::make_unique<estimation::DekfEstimator>(scenario);
  }
  throw std::logic_error("MakeEstimator: unhandled estimator type");
}

std::unique_ptr<Controller> MakeController(const config::Scenario& scenario) {
  switch (scenario.controller.type) {
    case config::ControllerType::kOpenLoop:
      return std::make_unique<control::OpenLoopController>(scenario);
    case config::ControllerType::kMpc:
      return std::make_unique<control::MpcController>(scenario);
  }
  throw std::logic_error("MakeController: unhandled controller type");
}

std::string ScenarioRun::Status() const {
  switch (outcome.reason) {
    case EndReason::kReachedEnd: return "complete";
    case EndReason::kTimeLimit: return "incomplete: t_end reached before the source finished at x_end";
    case EndReason::kStopped: return "stopped: interrupted by a signal";
  }
  return "unknown";
}

ScenarioRun RunScenario(const config::Scenario& scenario, const std::atomic<bool>* stop) {
  const plant::CuringPlant plant(scenario);
  const plant::IrCamera camera(scenario.sensor.noise_std);
  const auto estimator = MakeEstimator(scenario);
  const auto controller = MakeController(scenario);
  HistoryRecorder recorder(plant.cell_centres(), plant.absorption());
  const RunOutcome outcome =
      RunClosedLoop(scenario, {plant, camera, *estimator, *controller}, recorder, stop);
  ScenarioRun run{outcome, recorder.history(), {}};
  run.metrics = ComputeMetrics(run.history, scenario);
  return run;
}

}  // namespace curesim::sim
