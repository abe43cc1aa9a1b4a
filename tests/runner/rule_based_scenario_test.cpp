// The rule-based controller in the loop (docs/rule-based.md): it reaches x_end on set points
// 0.3-0.9.
#include <gtest/gtest.h>

#include <string>

#include "curesim/config/load.hpp"
#include "curesim/runner/run_scenario.hpp"
#include "support/config_helpers.hpp"

namespace curesim::runner {
namespace {

class RuleBasedLoop : public ::testing::TestWithParam<double> {};

// On the DEKF's estimate, uniform-low's panel with the set point from 0.3 to 0.9 (t_end 40 s, so
// that the slow scan of 0.9 fits): the source reaches x_end and the mean cure the set point.
TEST_P(RuleBasedLoop, ReachesTheEndAtTheSetPoint) {
  const double setpoint = GetParam();
  const config::Scenario s =
      config::LoadScenarioFile(testing::SourcePath("scenarios/uniform-low.yaml"),
                               {{"controller.type=rule_based"},
                                {"setpoint.cure=" + std::to_string(setpoint)},
                                {"time.t_end=40"}});
  const ScenarioRun run = RunScenario(s);
  EXPECT_EQ(run.Status(), "complete");
  EXPECT_NEAR(run.history.position.back(), s.actuator.x_end, 1e-9);
  EXPECT_NEAR(run.metrics.cure_mean, setpoint, 0.02);
  EXPECT_LE(run.metrics.cure_rms_deviation, 0.025);
}

INSTANTIATE_TEST_SUITE_P(SetPoints, RuleBasedLoop, ::testing::Values(0.3, 0.5, 0.7, 0.9));

}  // namespace
}  // namespace curesim::runner
