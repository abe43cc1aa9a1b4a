// Closed-loop outcome targets of the MPC (docs/mpc.md section 11) on the shipped scenario
// files, with the perfect estimator and the default camera noise: final cure over
// [x_start, x_end], the paper's operating modes, and no stall over the set points 0.3 .. 0.9.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "curesim/config/load.hpp"
#include "curesim/runner/run_scenario.hpp"

namespace curesim::runner {
namespace {

// The shipped scenario with the perfect estimator (isolating the controller; the DEKF in
// the loop is tested in closed_loop_dekf_test.cpp).
config::Scenario Load(const std::string& name, std::vector<config::Override> overrides = {}) {
  overrides.insert(overrides.begin(), {"estimator.type=perfect"});
  return config::LoadScenarioFile(CURESIM_SOURCE_DIR "/scenarios/" + name + ".yaml", overrides);
}

// Fractions of the moving steps (v > 0) with the source in [lo, hi] that satisfy a predicate.
struct Modes {
  int moving = 0;
  double fast = 0.0;             // v >= 0.9 v_max
  double fastest = 0.0;          // v >= 0.95 v_max
  double below_max_speed = 0.0;  // v < 0.99 v_max
  double full_power = 0.0;       // phi >= 0.95 phi_max
  double inner_power = 0.0;      // 0 < phi < phi_max
  double below_max_power = 0.0;  // phi < phi_max
  double median_velocity = 0.0;
};

Modes OperatingModes(const loop::RunHistory& h, const config::Scenario& s, double lo, double hi) {
  Modes m;
  const double v_max = s.actuator.velocity_max, p_max = s.source.power_max;
  std::vector<double> velocities;
  int fast = 0, fastest = 0, below_speed = 0, full = 0, inner = 0, below_power = 0;
  for (std::size_t k = 0; k < h.steps(); ++k) {
    if (h.velocity[k] <= 0.0 || h.position[k] < lo || h.position[k] > hi) continue;
    ++m.moving;
    velocities.push_back(h.velocity[k]);
    fast += h.velocity[k] >= 0.9 * v_max;
    fastest += h.velocity[k] >= 0.95 * v_max;
    below_speed += h.velocity[k] < 0.99 * v_max;
    full += h.power[k] >= 0.95 * p_max;
    inner += h.power[k] > 0.0 && h.power[k] < p_max;
    below_power += h.power[k] < p_max;
  }
  if (m.moving == 0) return m;
  const double n = m.moving;
  m.fast = fast / n;
  m.fastest = fastest / n;
  m.below_max_speed = below_speed / n;
  m.full_power = full / n;
  m.inner_power = inner / n;
  m.below_max_power = below_power / n;
  std::nth_element(velocities.begin(), velocities.begin() + velocities.size() / 2,
                   velocities.end());
  m.median_velocity = velocities[velocities.size() / 2];
  return m;
}

void ExpectStartsAtFullPowerAtRestAndEndsOff(const loop::RunHistory& h, const config::Scenario& s) {
  // At rest while the power ramps up at the maximum slew to full power.
  std::size_t k = 0;
  for (; k < h.steps() && h.power[k] < s.source.power_max; ++k) {
    EXPECT_EQ(h.velocity[k], 0.0) << "step " << k;
    EXPECT_NEAR(h.power[k], (k + 1) * s.actuator.power_slew_max * s.source.power_max, 1e-9);
  }
  ASSERT_LT(k, h.steps());
  EXPECT_EQ(h.velocity[k], 0.0) << "full power reached at rest";
  // Stops at x_end with the lamp off.
  EXPECT_NEAR(h.position.back(), s.actuator.x_end, 1e-9);
  EXPECT_EQ(h.power.back(), 0.0);
}

TEST(MpcScenario, UniformLowRegulatesCureAtFullSpeed) {
  const config::Scenario s = Load("uniform-low");
  ASSERT_EQ(s.controller.type, config::ControllerType::kMpc);
  const ScenarioRun run = RunScenario(s);
  ASSERT_EQ(run.outcome.reason, loop::EndReason::kReachedEnd);
  EXPECT_LE(run.metrics.cure_rms_deviation, 0.01);
  EXPECT_LE(run.metrics.cure_max_deviation, 0.04);
  ExpectStartsAtFullPowerAtRestAndEndsOff(run.history, s);
  const Modes m = OperatingModes(run.history, s, s.actuator.x_start, s.actuator.x_end);
  EXPECT_GE(m.fast, 0.9) << "runs at >= 90 % of max speed over most of the scan";
  EXPECT_GE(m.inner_power, 0.9) << "power strictly between its limits";
}

TEST(MpcScenario, UniformHighRegulatesCureAtFullPower) {
  const config::Scenario s = Load("uniform-high");
  ASSERT_EQ(s.controller.type, config::ControllerType::kMpc);
  const ScenarioRun run = RunScenario(s);
  ASSERT_EQ(run.outcome.reason, loop::EndReason::kReachedEnd);
  EXPECT_LE(run.metrics.cure_rms_deviation, 0.01);
  EXPECT_LE(run.metrics.cure_max_deviation, 0.04);
  ExpectStartsAtFullPowerAtRestAndEndsOff(run.history, s);
  const Modes m = OperatingModes(run.history, s, s.actuator.x_start, s.actuator.x_end);
  EXPECT_GE(m.full_power, 0.9) << "power >= 95 % of max over most of the scan";
  EXPECT_GE(m.below_max_speed, 0.9) << "velocity regulated below its maximum";
  EXPECT_LT(m.median_velocity, 0.8 * s.actuator.velocity_max);
}

TEST(MpcScenario, UnevenCombinesBothModes) {
  const config::Scenario s = Load("uneven");
  ASSERT_EQ(s.controller.type, config::ControllerType::kMpc);
  const ScenarioRun run = RunScenario(s);
  ASSERT_EQ(run.outcome.reason, loop::EndReason::kReachedEnd);
  EXPECT_LE(run.metrics.cure_rms_deviation, 0.015);
  EXPECT_LE(run.metrics.cure_max_deviation, 0.04);
  // Low zone (eta 0.6 over 0.35-0.55 m): full power, velocity below max.
  const Modes low = OperatingModes(run.history, s, 0.37, 0.53);
  EXPECT_GE(low.full_power, 0.9);
  EXPECT_GE(low.below_max_speed, 0.9);
  // High zone (eta 1.4 over 0.8-1.0 m): velocity at max, power below max.
  const Modes high = OperatingModes(run.history, s, 0.82, 0.98);
  EXPECT_GE(high.fast, 0.9);
  EXPECT_GE(high.median_velocity, 0.95 * s.actuator.velocity_max);
  EXPECT_GE(high.below_max_power, 0.9);
}

// No stall at any set point. 0.9 needs about 0.07 m/s at full power, a ~15 s scan: t_end = 18 s.
class MpcSetpointSweep : public testing::TestWithParam<double> {};

TEST_P(MpcSetpointSweep, ReachesTheEndAndRegulates) {
  const double setpoint = GetParam();
  const config::Scenario s =
      Load("uniform-low", {{"setpoint.cure=" + std::to_string(setpoint)}, {"time.t_end=18"}});
  const ScenarioRun run = RunScenario(s);
  ASSERT_EQ(run.outcome.reason, loop::EndReason::kReachedEnd) << "stalled";
  EXPECT_LE(run.metrics.cure_rms_deviation, 0.02);
  EXPECT_LE(run.metrics.cure_max_deviation, 0.04);
  if (setpoint <= 0.8) {
    EXPECT_LT(run.metrics.process_time_s, 12.0) << "within the default t_end";
  }
}

INSTANTIATE_TEST_SUITE_P(UniformAbsorption, MpcSetpointSweep,
                         testing::Values(0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9),
                         [](const testing::TestParamInfo<double>& info) {
                           return "Setpoint0" +
                                  std::to_string(static_cast<int>(info.param * 10.0 + 0.5));
                         });

// The paper's formulation taken literally (docs/mpc.md section 10) is kept as an option; this pins
// the documented failure: it dwells at x_start, switches the power off and never moves again.
TEST(MpcScenario, PaperFormulationStallsAtTheStart) {
  const config::Scenario s = Load("uniform-low", {{"controller.mpc.formulation=paper"}});
  const ScenarioRun run = RunScenario(s);
  EXPECT_EQ(run.outcome.reason, loop::EndReason::kTimeLimit);
  EXPECT_LT(*std::max_element(run.history.position.begin(), run.history.position.end()),
            s.actuator.x_start + 0.05);
  EXPECT_GT(run.metrics.cure_rms_deviation, 0.3);
}

// A capped solver is data, not a failure: with one iteration per step (of the active set, then of
// SLSQP) many solves stop at the cap (status kMaxIterations), the plan's own move is applied, and
// the scan still meets its targets.
TEST(MpcScenario, IterationCapFallsBackToThePlanAndStillRegulates) {
  // position_increment_weight 1e-3: a weak pull to the plan's speed, so that one iteration rarely
  // suffices (with the default 0.1 the warm start is optimal on most steps).
  const config::Scenario s =
      Load("uniform-low", {{"controller.mpc.solver.max_iterations=1"},
                           {"controller.mpc.position_increment_weight=1e-3"}});
  const ScenarioRun run = RunScenario(s);
  ASSERT_EQ(run.outcome.reason, loop::EndReason::kReachedEnd);
  const auto capped = std::count(run.history.solver_status.begin(), run.history.solver_status.end(),
                                 signals::SolveReport::kMaxIterations);
  EXPECT_GT(capped, 10);
  EXPECT_LE(run.metrics.cure_rms_deviation, 0.01);
  EXPECT_LE(run.metrics.cure_max_deviation, 0.04);
}

}  // namespace
}  // namespace curesim::runner
