// When a run did its job: the status rule (ScenarioRun::Failed) on counted outcomes, a run whose
// every solve fails, the shipped scenarios that never fail, and the history a run holds against
// the cost ValidateScenario estimates for it.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "curesim/config/load.hpp"
#include "curesim/runner/run_scenario.hpp"
#include "support/config_helpers.hpp"

namespace curesim::runner {
namespace {

ScenarioRun Counted(loop::EndReason reason, std::int64_t steps, std::int64_t fallbacks) {
  return {{reason, plant::PlantState{}, steps, fallbacks}, {}, {}, {}};
}

TEST(RunStatus, FailsWhenMoreThanHalfTheStepsFellBack) {
  EXPECT_FALSE(Counted(loop::EndReason::kReachedEnd, 100, 50).Failed());
  EXPECT_EQ(Counted(loop::EndReason::kReachedEnd, 100, 50).Status(), "complete");
  const ScenarioRun failed = Counted(loop::EndReason::kReachedEnd, 100, 51);
  EXPECT_TRUE(failed.Failed());
  EXPECT_EQ(failed.Status(),
            "failed: the controller's solve failed on 51 of 100 control steps (its fallback "
            "input held); a run fails when more than half do");
  EXPECT_TRUE(IsFailedStatus(failed.Status()));
  // Out of time, and failing: the failure is what the status says.
  EXPECT_TRUE(Counted(loop::EndReason::kTimeLimit, 10, 10).Failed());
  EXPECT_FALSE(IsFailedStatus(Counted(loop::EndReason::kTimeLimit, 10, 0).Status()));
  // A stopped run is stopped, whatever its solves did.
  EXPECT_FALSE(Counted(loop::EndReason::kStopped, 10, 10).Failed());
}

TEST(RunStatus, EverySolveFailingIsAFailedRunNotAComplete) {
  // A lamp of 1e300 W, past the loader's bound: every MPC solve fails and the lamp stays off.
  config::Scenario s = config::LoadScenarioFile(testing::SourcePath("scenarios/uneven.yaml"));
  s.source.power_max = 1.0e300;
  config::ModelFromTruth(s);  // the controller's lamp too
  const ScenarioRun run = RunScenario(s);
  // Every step that solved fell back; the steps whose input the MPC's guards set solve nothing
  // (status 0: with the lamp off, the arrival at x_end).
  const std::vector<int>& status = run.history.solver_status;
  ASSERT_EQ(static_cast<std::int64_t>(status.size()), run.outcome.control_steps);
  const auto solved = static_cast<std::int64_t>(std::count_if(
      status.begin(), status.end(), [](int s) { return s != signals::SolveReport::kNotRun; }));
  EXPECT_EQ(run.outcome.fallback_steps, solved);
  EXPECT_GE(solved, run.outcome.control_steps - 2);
  EXPECT_TRUE(run.Failed());
  EXPECT_EQ(run.Status().rfind("failed: the controller's solve failed on ", 0), 0u) << run.Status();
}

TEST(RunStatus, ShippedScenariosNeverFallBackWithEitherEstimator) {
  for (const char* name : {"uniform-low", "uniform-high", "uneven"}) {
    for (const char* estimator : {"dekf", "perfect"}) {
      const config::Scenario s =
          config::LoadScenarioFile(testing::SourcePath(std::string("scenarios/") + name + ".yaml"),
                                   {{std::string("estimator.type=") + estimator}});
      const ScenarioRun run = RunScenario(s);
      EXPECT_EQ(run.outcome.fallback_steps, 0) << name << ", " << estimator;
      EXPECT_EQ(run.Status(), "complete") << name << ", " << estimator;
    }
  }
}

TEST(RunCost, HistoryHoldsExactlyTheEstimatedBytes) {
  // A parked source: the run lasts its whole t_end, the case the estimate is for.
  const config::Scenario s = config::LoadScenarioText(
      "time: {t_end: 1}\ntarget: {cells: 30}\ncontroller: {type: open_loop, velocity: 0}\n",
      "s.yaml");
  const ScenarioRun run = RunScenario(s);
  ASSERT_EQ(run.outcome.reason, loop::EndReason::kTimeLimit);
  const loop::RunHistory& h = run.history;
  const auto doubles = [](const std::vector<double>& v) { return 8.0 * v.size(); };
  const double bytes =
      doubles(h.time) + doubles(h.position) + doubles(h.velocity) + doubles(h.power) +
      doubles(h.plant_cure) + doubles(h.plant_temperature) + doubles(h.sensor_temperature) +
      doubles(h.estimate_cure) + doubles(h.estimate_absorption) + doubles(h.estimate_cure_std) +
      doubles(h.estimate_absorption_std) + doubles(h.estimate_thermal_gain) +
      doubles(h.estimate_thermal_gain_std) + doubles(h.solve_time) + doubles(h.solver_cost) +
      4.0 * h.solver_status.size() + 4.0 * h.solver_iterations.size();
  const config::RunCost cost = config::EstimateRunCost(s);
  EXPECT_EQ(static_cast<double>(run.outcome.control_steps), cost.records);
  EXPECT_EQ(bytes, cost.history_bytes);
}

}  // namespace
}  // namespace curesim::runner
