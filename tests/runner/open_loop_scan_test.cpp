// Constant-speed open-loop scans reproduce the check figures of model.md section 1, which pin the
// default parameters: cure averaged over 0.3-1.1 m, and the peak temperature rise.
#include <gtest/gtest.h>

#include "curesim/runner/run_scenario.hpp"

namespace curesim::runner {
namespace {

struct CheckFigure {
  double velocity_mps;
  double power_w;
  double mean_cure;  // model.md: "about"
};

double MeanCure(const loop::RunHistory& h, double lo, double hi) {
  const std::size_t n = h.cells(), k = h.steps();
  double sum = 0.0;
  int count = 0;
  for (std::size_t j = 0; j < n; ++j) {
    if (h.x[j] < lo || h.x[j] > hi) continue;
    sum += h.plant_cure[(k - 1) * n + j];
    ++count;
  }
  return sum / count;
}

config::Scenario OpenLoopScan(double velocity, double power) {
  config::Scenario s;
  s.controller.type = config::ControllerType::kOpenLoop;
  s.controller.velocity = velocity;
  s.controller.power = power;
  s.time.t_end = 15.0;
  s.sensor.noise_std = 0.0;
  return s;
}

class OpenLoopCheckFigures : public testing::TestWithParam<CheckFigure> {};

TEST_P(OpenLoopCheckFigures, MeanCureOverTheMiddleOfThePanel) {
  const CheckFigure f = GetParam();
  const ScenarioRun run = RunScenario(OpenLoopScan(f.velocity_mps, f.power_w));
  ASSERT_EQ(run.outcome.reason, loop::EndReason::kReachedEnd);
  EXPECT_NEAR(MeanCure(run.history, 0.3, 1.1), f.mean_cure, 0.02);
}

INSTANTIATE_TEST_SUITE_P(ModelMd, OpenLoopCheckFigures,
                         testing::Values(CheckFigure{0.2, 300.0, 0.62},
                                         CheckFigure{0.2, 150.0, 0.50},
                                         CheckFigure{0.1, 300.0, 0.84}));

TEST(OpenLoopScan, PeakTemperatureRiseIsThreeToSixKelvin) {
  for (const auto& [v, p] : {std::pair{0.2, 300.0}, std::pair{0.1, 300.0}}) {
    const ScenarioRun run = RunScenario(OpenLoopScan(v, p));
    const double rise = run.metrics.peak_temperature_k - 298.0;
    EXPECT_GE(rise, 3.0) << v << " m/s";
    EXPECT_LE(rise, 6.0) << v << " m/s";
  }
}

TEST(OpenLoopScan, EndsAtXEndWithPowerOffAndCountsEnergy) {
  const ScenarioRun run = RunScenario(OpenLoopScan(0.2, 300.0));
  const loop::RunHistory& h = run.history;
  EXPECT_NEAR(h.position.back(), 1.2, 1e-9);
  EXPECT_EQ(h.power.back(), 0.0);
  EXPECT_EQ(h.velocity.back(), 0.0);
  // Power integral of the recorded (held) inputs equals the plant's energy counter.
  double energy = 0.0;
  for (std::size_t k = 0; k + 1 < h.steps(); ++k) energy += h.power[k] * 0.05;
  EXPECT_NEAR(run.metrics.energy_j, energy, 1e-9 * energy);
  // 1 m at 0.2 m/s is 5 s of travel, plus the power ramps at both ends.
  EXPECT_GT(run.metrics.process_time_s, 5.0);
  EXPECT_LT(run.metrics.process_time_s, 6.0);
}

}  // namespace
}  // namespace curesim::runner
