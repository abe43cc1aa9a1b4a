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

// The estimator and the controller the scenario names, computing with its `material` and `source`:
// RunScenario passes them config::BeliefOf(scenario), the model, except to the oracle
// (`controller.type: oracle`), which it passes the scenario itself: the oracle is the bound with
// full knowledge of the truth. The estimator is wired to the camera or (`perfect`) to the
// plant's truth.
std::unique_ptr<loop::Estimator> MakeEstimator(const config::Scenario& scenario,
                                               const plant::CuringPlant& plant);
std::unique_ptr<loop::Controller> MakeController(const config::Scenario& scenario);

// A run fails when its controller held its fallback input (SolveReport::fallback: the solve
// failed) on more than this share of the control steps: the input was then not the controller's
// but the safe one, so the result says nothing about the controller. The shipped scenarios fall
// back on none of their steps, with either estimator; an MPC held to one solver iteration
// (controller.mpc.solver.max_iterations: 1) falls back on 30-75% of them and so fails most runs,
// although the plan it falls back on still cures well.
inline constexpr double kMaxFallbackShare = 0.5;

struct ScenarioRun {
  loop::RunOutcome outcome;
  loop::RunHistory history;
  loop::RunMetrics metrics;
  std::string scenario_yaml;  // what RunAndWrite wrote to /input/scenario (empty otherwise)

  // More than kMaxFallbackShare of the control steps fell back (never for a stopped run).
  bool Failed() const;
  // `failed: ...` when Failed(); else `complete`, or why not (the source did not reach x_end,
  // the run was stopped).
  std::string Status() const;
};

// Whether a run file's status (ScenarioRun::Status) says the run failed.
bool IsFailedStatus(const std::string& status);

// Throws common::NumericalError when the state or the estimate becomes non-finite.
ScenarioRun RunScenario(const config::Scenario& scenario, const std::atomic<bool>* stop = nullptr);

// Runs the scenario and, unless a stop request ended it, writes its run file at `path` (a failed
// run's too: its status says why, and its datasets show how)
// (io::WriteRunFile) with `origin`'s command line, creation time and host; the file's seed, status,
// metrics and resolved scenario are the run's. The one way `curesim run` and every run of a sweep
// make their file. Throws what RunScenario and WriteRunFile throw.
ScenarioRun RunAndWrite(const config::Scenario& scenario, const std::string& path,
                        const io::Provenance& origin, const std::atomic<bool>* stop = nullptr);

}  // namespace curesim::runner
