// The shipped panels' outcomes (docs/panels.md section 5): the DEKF from the camera's 2-D frames
// and the MPC along the raster path, over the interior the scenarios' `setpoint.margin` leaves
// (0.1 m in from the scan's ends and the first and last pass: x 0.3-1.1 m, y 0.2-0.4 m), against
// the targets the panels are held to and the open-loop raster tuned for the nominal panel.
// These whole runs (about 5 s each in Release) are left out of the sanitized suite, which runs
// the same code on small panels (MpcPanel.*, Dekf2dPanel.*).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "curesim/config/load.hpp"
#include "curesim/runner/run_scenario.hpp"

namespace curesim::runner {
namespace {

config::Scenario Shipped(const std::string& name, const std::vector<config::Override>& o = {}) {
  return config::LoadScenarioFile(CURESIM_SOURCE_DIR "/scenarios/" + name + ".yaml", o);
}

// Each shipped panel's closed loop, run once for all the tests here.
const ScenarioRun& ClosedLoop(const std::string& name) {
  static std::map<std::string, ScenarioRun> runs;
  const auto found = runs.find(name);
  if (found != runs.end()) return found->second;
  return runs.emplace(name, RunScenario(Shipped(name))).first->second;
}

// The open-loop raster of the scenario file (the power tuned on the nominal panel).
ScenarioRun OpenLoop(const std::string& name) {
  return RunScenario(Shipped(name, {{"controller.type=open_loop"}, {"estimator.type=perfect"}}));
}

// The share of the interior's cells whose final eta estimate is within `tolerance` of the truth.
double ShareOfEtaWithin(const std::string& name, const ScenarioRun& run, double tolerance) {
  const config::Scenario s = Shipped(name);
  const loop::RunHistory& h = run.history;
  const std::span<const double> eta = h.LastFrame(h.estimate_absorption);
  int cells = 0, within = 0;
  for (std::size_t j = 0; j < h.cells(); ++j) {
    const double x = h.x[static_cast<Eigen::Index>(j % h.x.size())];
    const double y = h.y[static_cast<Eigen::Index>(j / h.x.size())];
    if (x < 0.3 || x > 1.1 || y < 0.2 || y > 0.4) continue;
    ++cells;
    const double truth = h.absorption[static_cast<Eigen::Index>(j)];
    if (std::abs(eta[j] / truth - 1.0) <= tolerance) ++within;
  }
  EXPECT_EQ(cells, 80 * 20);
  return static_cast<double>(within) / cells;
}

void ExpectEveryPassScannedWithoutFallback(const std::string& name, const ScenarioRun& run) {
  const config::Scenario s = Shipped(name);
  ASSERT_EQ(s.estimator.type, config::EstimatorType::kDekf);
  ASSERT_EQ(s.controller.type, config::ControllerType::kMpc);
  EXPECT_EQ(run.outcome.reason, loop::EndReason::kReachedEnd);
  EXPECT_EQ(run.outcome.fallback_steps, 0);
  EXPECT_EQ(run.outcome.final_state.path.pass, s.actuator.path.count - 1);
}

TEST(PanelScenario, UniformPanelEndsOnTargetOverTheInterior) {
  // Measured (seed 1): RMS 0.0040, max 0.0120; eta max relative error 0.0004.
  const ScenarioRun& run = ClosedLoop("panel-2d");
  ExpectEveryPassScannedWithoutFallback("panel-2d", run);
  std::printf("panel-2d: RMS %.4f max %.4f, eta max rel. %.4f\n", run.metrics.cure_rms_deviation,
              run.metrics.cure_max_deviation, run.metrics.estimate_absorption_max_relative_error);
  EXPECT_LE(run.metrics.cure_rms_deviation, 0.01);
  EXPECT_LE(run.metrics.cure_max_deviation, 0.04);
  EXPECT_NEAR(run.metrics.cure_mean, 0.6, 0.005);
  EXPECT_LE(run.metrics.estimate_absorption_max_relative_error, 0.10);
  EXPECT_EQ(ShareOfEtaWithin("panel-2d", run, 0.10), 1.0);
}

TEST(PanelScenario, UnevenPanelEndsOnTargetOverTheInterior) {
  // Measured (seed 1): RMS 0.0122, max 0.0427.
  const ScenarioRun& run = ClosedLoop("panel-2d-uneven");
  ExpectEveryPassScannedWithoutFallback("panel-2d-uneven", run);
  std::printf("panel-2d-uneven: RMS %.4f max %.4f\n", run.metrics.cure_rms_deviation,
              run.metrics.cure_max_deviation);
  EXPECT_LE(run.metrics.cure_rms_deviation, 0.02);
  EXPECT_LE(run.metrics.cure_max_deviation, 0.06);
  EXPECT_NEAR(run.metrics.cure_mean, 0.6, 0.005);
}

TEST(PanelScenario, UnevenPanelsEtaEstimateIsWithinTenPercentOverTheInterior) {
  // Measured (seed 1): every interior cell, the worst 9.2 % off on the low patch's ramp. Seeds 2
  // and 3 have one such cell at 10.4 % and 15.6 % (docs/panels.md section 5).
  const ScenarioRun& run = ClosedLoop("panel-2d-uneven");
  const double share = ShareOfEtaWithin("panel-2d-uneven", run, 0.10);
  std::printf("panel-2d-uneven: eta within 10 %% on %.4f of the interior, worst %.4f\n", share,
              run.metrics.estimate_absorption_max_relative_error);
  EXPECT_EQ(share, 1.0);
  EXPECT_LE(run.metrics.estimate_absorption_max_relative_error, 0.10);
}

TEST(PanelScenario, TheOpenLoopRasterIsSeveralTimesWorse) {
  // At least 4x in RMS on the uneven panel. Measured: 0.0519 / 0.0122 = 4.3x (seeds 2, 3: 4.2x);
  // the uniform panel: 0.0184 / 0.0040 = 4.6x.
  for (const char* name : {"panel-2d", "panel-2d-uneven"}) {
    const ScenarioRun open = OpenLoop(name);
    const ScenarioRun& closed = ClosedLoop(name);
    std::printf("%s: open loop RMS %.4f max %.4f; closed loop RMS %.4f max %.4f\n", name,
                open.metrics.cure_rms_deviation, open.metrics.cure_max_deviation,
                closed.metrics.cure_rms_deviation, closed.metrics.cure_max_deviation);
    EXPECT_GT(open.metrics.cure_max_deviation, 2.0 * closed.metrics.cure_max_deviation) << name;
    EXPECT_GT(open.metrics.cure_rms_deviation, 4.0 * closed.metrics.cure_rms_deviation) << name;
  }
}

}  // namespace
}  // namespace curesim::runner
