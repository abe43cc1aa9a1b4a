// Block factory and the run of one scenario.
#include "curesim/runner/run_scenario.hpp"

#include "curesim/config/load.hpp"
#include "curesim/control/mpc_controller.hpp"
#include "curesim/control/open_loop_controller.hpp"
#include "curesim/control/oracle_controller.hpp"
#include "curesim/control/rule_based_controller.hpp"
#include "curesim/estimation/dekf_estimator.hpp"
#include "curesim/estimation/perfect_estimator.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "curesim/plant/ir_camera.hpp"

namespace curesim::runner {

std::unique_ptr<loop::Estimator> MakeEstimator(const config::Scenario& scenario,
                                               const plant::CuringPlant& plant) {
  switch (scenario.estimator.type) {
    case config::EstimatorType::kPerfect:
      return std::make_unique<loop::TruthEstimator<estimation::PerfectEstimator>>(
          plant.absorption(), plant.thermal_gain());
    case config::EstimatorType::kDekf:
      return std::make_unique<loop::FrameEstimator<estimation::DekfEstimator>>(scenario);
  }
  throw std::logic_error("MakeEstimator: unhandled estimator type");
}

std::unique_ptr<loop::Controller> MakeController(const config::Scenario& scenario) {
  switch (scenario.controller.type) {
    case config::ControllerType::kOpenLoop:
      return std::make_unique<loop::ControllerBlock<control::OpenLoopController>>(scenario);
    case config::ControllerType::kMpc:
      return std::make_unique<loop::ControllerBlock<control::MpcController>>(scenario);
    case config::ControllerType::kRuleBased:
      return std::make_unique<loop::ControllerBlock<control::RuleBasedController>>(scenario);
    case config::ControllerType::kOracle:
      return std::make_unique<loop::ControllerBlock<control::OracleController>>(scenario);
  }
  throw std::logic_error("MakeController: unhandled controller type");
}

bool ScenarioRun::Failed() const {
  if (outcome.reason == loop::EndReason::kStopped || outcome.control_steps <= 0) return false;
  return static_cast<double>(outcome.fallback_steps) >
         kMaxFallbackShare * static_cast<double>(outcome.control_steps);
}

std::string ScenarioRun::Status() const {
  if (Failed()) {
    return "failed: the controller's solve failed on " + std::to_string(outcome.fallback_steps) +
           " of " + std::to_string(outcome.control_steps) +
           " control steps (its fallback input held); a run fails when more than half do";
  }
  switch (outcome.reason) {
    case loop::EndReason::kReachedEnd:
      return "complete";
    case loop::EndReason::kTimeLimit:
      return "incomplete: t_end reached before the source finished at x_end";
    case loop::EndReason::kStopped:
      return "stopped: interrupted by a signal";
  }
  return "unknown";
}

bool IsFailedStatus(const std::string& status) { return status.starts_with("failed"); }

ScenarioRun RunScenario(const config::Scenario& scenario, const std::atomic<bool>* stop) {
  const plant::CuringPlant plant(scenario);
  const plant::IrCamera camera(scenario.sensor.noise_std);
  // The estimator and the controller compute with the model; plant, camera and loop the truth.
  const config::Scenario belief = config::BeliefOf(scenario);
  const auto estimator = MakeEstimator(belief, plant);
  // The oracle is the bound with full knowledge: it plans on the truth itself.
  const bool knows_truth = scenario.controller.type == config::ControllerType::kOracle;
  const auto controller = MakeController(knows_truth ? scenario : belief);
  // Room for every record of a run that lasts t_end: the history never reallocates. The (time, x)
  // records only as far as the output level writes them (the metrics need the last alone).
  const auto records = static_cast<std::size_t>(config::LastControlStep(scenario) + 1);
  const loop::FrameRecords frames{scenario.output.level != config::OutputLevel::kFull,
                                  scenario.output.frame_interval};
  loop::HistoryRecorder recorder(plant.cell_centres(), plant.absorption(), records, frames,
                                 plant.row_centres());
  const loop::RunOutcome outcome =
      loop::RunClosedLoop(scenario, {plant, camera, *estimator, *controller}, recorder, stop);
  ScenarioRun run{outcome, recorder.TakeHistory(), {}, {}};
  run.metrics = loop::ComputeMetrics(run.history, scenario);
  return run;
}

ScenarioRun RunAndWrite(const config::Scenario& scenario, const std::string& path,
                        const io::Provenance& origin, const std::atomic<bool>* stop) {
  ScenarioRun run = RunScenario(scenario, stop);
  if (run.outcome.reason == loop::EndReason::kStopped) return run;
  io::Provenance provenance = origin;
  provenance.seed = scenario.seed;
  provenance.status = run.Status();
  run.scenario_yaml = config::ScenarioToYaml(scenario);
  io::WriteRunFile(path, {run.history, run.metrics.Named(), run.scenario_yaml, provenance,
                          scenario.output.level, scenario.output.frames});
  return run;
}

}  // namespace curesim::runner
