#pragma once
// One whole run of a scenario: builds the plant, camera, estimator and controller the scenario
// names, runs the closed loop with a history recorder and computes the metrics. The same entry
// point serves `curesim run` and every run of a sweep.

#include <atomic>
#include <memory>

#include "curesim/config/scenario.hpp"
#include "curesim/sim/blocks.hpp"
#include "curesim/sim/closed_loop.hpp"
#include "curesim/sim/metrics.hpp"
#include "curesim/sim/run_history.hpp"

namespace curesim::sim {

std::unique_ptr<Estimator> MakeEstimator(const config::Scenario& scenario);
std::unique_ptr<Controller> MakeController(const config::Scenario& scenario);

struct ScenarioRun {
  RunOutcome outcome;
  RunHistory history;
  RunMetrics metrics;

  // `complete`, or why not (the source did not reach x_end, the run was stopped).
  std::string Status() const;
};

// Throws NumericalError when the state or the estimate becomes non-finite.
ScenarioRun RunScenario(const config::Scenario& scenario, const std::atomic<bool>* stop = nullptr);

}  // namespace curesim::sim
