#pragma once
// One whole run of a scenario: builds the plant, camera, estimator and controller the scenario
// names, runs the closed loop with a history recorder and computes the metrics. The same entry
// point serves `curesim run` and every run of a sweep.

#include <atomic>
#include <memory>
#include <string>

#include "curesim/config/scenario.hpp"
#include "curesim/io/run_file.hpp"
#include "curesim/loop/blocks.hpp"
#include "curesim/loop/closed_loop.hpp"
#include "curesim/loop/metrics.hpp"
#include "curesim/loop/run_history.hpp"
#include "curesim/plant/curing_plant.hpp"

namespace curesim::runner {

// The estimator the scenario names, wired to the camera or (`perfect`) to the plant's truth.
std::unique_ptr<loop::Estimator> MakeEstimator(const config::Scenario& scenario,
                                               const plant::CuringPlant& plant);
std::unique_ptr<loop::Controller> MakeController(const config::Scenario& scenario);

struct ScenarioRun {
  loop::RunOutcome outcome;
  loop::RunHistory history;
  loop::RunMetrics metrics;

  // `complete`, or why not (the source did not reach x_end, the run was stopped).
  std::string Status() const;
};

// Throws common::NumericalError when the state or the estimate becomes non-finite.
ScenarioRun RunScenario(const config::Scenario& scenario, const std::atomic<bool>* stop = nullptr);

// Runs the scenario and, unless a stop request ended it, writes its run file at `path`
// (io::WriteRunFile) with `origin`'s command line, creation time and host; the file's seed, status,
// metrics and resolved scenario are the run's. The one way `curesim run` and every run of a sweep
// make their file. Throws what RunScenario and WriteRunFile throw.
ScenarioRun RunAndWrite(const config::Scenario& scenario, const std::string& path,
                        const io::Provenance& origin, const std::atomic<bool>* stop = nullptr);

}  // namespace curesim::runner
