// The full closed loop on the shipped scenarios: the MPC acts on the dual EKF's estimate
// (camera noise 0.1 K), never on the plant. Targets on the final cure over [x_start, x_end], the
// final cure estimate, the operating modes on the uneven panel, and the open-loop baseline.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "curesim/config/load.hpp"
#include "curesim/runner/run_scenario.hpp"

namespace curesim::runner {
namespace {

config::Scenario Shipped(const std::string& name, const std::vector<config::Override>& o = {}) {
  return config::LoadScenarioFile(CURESIM_SOURCE_DIR "/scenarios/" + name + ".yaml", o);
}

struct Target {
  const char* scenario;
  double rms;
  double max;
};

class DekfClosedLoop : public testing::TestWithParam<Target> {};

TEST_P(DekfClosedLoop, MeetsTheCureAndEstimateTargets) {
  const Target target = GetParam();
  const config::Scenario s = Shipped(target.scenario);
  ASSERT_EQ(s.estimator.type, config::EstimatorType::kDekf);
  ASSERT_EQ(s.controller.type, config::ControllerType::kMpc);
  const ScenarioRun run = RunScenario(s);
  ASSERT_EQ(run.outcome.reason, loop::EndReason::kReachedEnd);
  EXPECT_LE(run.metrics.cure_rms_deviation, target.rms);
  EXPECT_LE(run.metrics.cure_max_deviation, target.max);
  EXPECT_LE(run.metrics.estimate_cure_rms_error, 0.01);
  EXPECT_LE(run.metrics.estimate_absorption_max_relative_error, 0.05);
}

INSTANTIATE_TEST_SUITE_P(Shipped, DekfClosedLoop,
                         testing::Values(Target{"uniform-low", 0.01, 0.04},
                                         Target{"uniform-high", 0.01, 0.04},
                                         Target{"uneven", 0.015, 0.04}),
                         [](const testing::TestParamInfo<Target>& info) {
                           std::string name = info.param.scenario;
                           for (char& c : name) c = c == '-' ? '_' : c;
                           return name;
                         });

// Fraction of the steps with the source inside [lo, hi] that satisfy `keep`.
template <class Predicate>
double Fraction(const loop::RunHistory& h, double lo, double hi, Predicate keep) {
  int inside = 0, kept = 0;
  for (std::size_t k = 0; k + 1 < h.steps(); ++k) {
    if (h.position[k] < lo || h.position[k] > hi) continue;
    ++inside;
    kept += keep(k);
  }
  return inside == 0 ? 0.0 : static_cast<double>(kept) / inside;
}

// The modes of paper Fig. 8 with the DEKF in the loop (docs/estimator.md, "Targets"): in the low
// zone power at
// >= 95 % of max while the velocity drops below its maximum, in the high zone velocity at >= 95 %
// of max while the power drops below its maximum (measured 1.00 on all four fractions, seeds 1-4,
// with the defaults position_increment_weight 0.1, plan.smoothing 0.1; docs/mpc.md section 11).
TEST(DekfClosedLoopUneven, LowZoneSlowsDownHighZoneTurnsThePowerDown) {
  const config::Scenario s = Shipped("uneven");
  const ScenarioRun run = RunScenario(s);
  const loop::RunHistory& h = run.history;
  const double p_max = s.source.power_max, v_max = s.actuator.velocity_max;
  // Low zone (eta 0.6, 0.35-0.55 m).
  const double low_slow =
      Fraction(h, 0.37, 0.53, [&](std::size_t k) { return h.velocity[k] < 0.95 * v_max; });
  const double low_full_power =
      Fraction(h, 0.37, 0.53, [&](std::size_t k) { return h.power[k] >= 0.95 * p_max; });
  // High zone (eta 1.4, 0.8-1.0 m).
  const double high_low_power =
      Fraction(h, 0.82, 0.98, [&](std::size_t k) { return h.power[k] < 0.95 * p_max; });
  const double high_full_speed =
      Fraction(h, 0.82, 0.98, [&](std::size_t k) { return h.velocity[k] >= 0.95 * v_max; });
  std::printf(
      "low zone: power >= 95 %% on %.2f of steps, velocity < 95 %% on %.2f; high zone: "
      "velocity >= 95 %% on %.2f, power < 95 %% on %.2f\n",
      low_full_power, low_slow, high_full_speed, high_low_power);
  EXPECT_GE(low_slow, 0.9);
  EXPECT_GE(high_low_power, 0.9);
  EXPECT_GE(low_full_power, 0.95);
  EXPECT_GE(high_full_speed, 0.95);
}

// Power of a full-speed open-loop scan whose mean final cure on a uniform (nominal) panel is the
// uneven scenario's set point, by bisection: the line tuned for nominal absorption.
std::string NominalOpenLoopPower() {
  static const std::string power = [] {
    double lo = 0.0, hi = 300.0;
    for (int i = 0; i < 30; ++i) {
      const double mid = 0.5 * (lo + hi);
      const ScenarioRun run =
          RunScenario(Shipped("uneven", {{"target.absorption=1.0"},
                                         {"estimator.type=perfect"},
                                         {"controller.type=open_loop"},
                                         {"controller.power=" + std::to_string(mid)}}));
      (run.metrics.cure_mean < 0.6 ? lo : hi) = mid;
    }
    return std::to_string(0.5 * (lo + hi));
  }();
  return power;
}

// The open-loop baseline on the uneven panel: the closed loop is several times more uniform.
TEST(DekfClosedLoopUneven, OpenLoopBaselineIsMuchWorse) {
  const ScenarioRun closed = RunScenario(Shipped("uneven"));
  const ScenarioRun open =
      RunScenario(Shipped("uneven", {{"controller.type=open_loop"},
                                     {"controller.velocity=0.2"},
                                     {"controller.power=" + NominalOpenLoopPower()}}));
  std::printf("open loop: RMS %.4f max %.4f; closed loop: RMS %.4f max %.4f\n",
              open.metrics.cure_rms_deviation, open.metrics.cure_max_deviation,
              closed.metrics.cure_rms_deviation, closed.metrics.cure_max_deviation);
  EXPECT_GT(open.metrics.cure_rms_deviation, 4.0 * closed.metrics.cure_rms_deviation);
  EXPECT_GT(open.metrics.cure_max_deviation, 2.0 * closed.metrics.cure_max_deviation);
}

// The rule-based controller (docs/rule-based.md), tuned on the uniform panels only, on the same
// estimate: it beats the open-loop line on the uneven panel (measured RMS 0.029 against 0.063).
TEST(DekfClosedLoopUneven, RuleBasedBeatsTheOpenLoop) {
  const ScenarioRun rules = RunScenario(Shipped("uneven", {{"controller.type=rule_based"}}));
  const ScenarioRun open =
      RunScenario(Shipped("uneven", {{"controller.type=open_loop"},
                                     {"controller.velocity=0.2"},
                                     {"controller.power=" + NominalOpenLoopPower()}}));
  std::printf("open loop: RMS %.4f max %.4f; rule-based: RMS %.4f max %.4f\n",
              open.metrics.cure_rms_deviation, open.metrics.cure_max_deviation,
              rules.metrics.cure_rms_deviation, rules.metrics.cure_max_deviation);
  EXPECT_EQ(rules.Status(), "complete");
  EXPECT_LT(rules.metrics.cure_rms_deviation, 0.6 * open.metrics.cure_rms_deviation);
  EXPECT_LT(rules.metrics.cure_max_deviation, open.metrics.cure_max_deviation);
}

}  // namespace
}  // namespace curesim::runner
