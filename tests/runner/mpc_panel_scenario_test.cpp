// Closed-loop outcomes of the tracking MPC on the shipped panels (docs/mpc.md section 12), with
// the perfect estimator: the final cure over the interior (0.1 m in from the scan's ends and from
// the outer passes: x 0.3-1.1, y 0.2-0.4 m), every pass scanned, no fallback.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "curesim/config/load.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "curesim/plant/grid.hpp"
#include "curesim/runner/run_scenario.hpp"

namespace curesim::runner {
namespace {

struct Interior {
  double rms = 0.0;
  double max = 0.0;
  int cells = 0;
};

Interior InteriorDeviation(const config::Scenario& s, const ScenarioRun& run) {
  const plant::CuringPlant plant(s);
  const Eigen::VectorXd cure = plant.Cure(run.outcome.final_state);
  const Eigen::VectorXd x = plant::CellCentres(s.target.length, s.target.cells);
  const Eigen::VectorXd y = plant::RowCentres(s.target);
  Interior out;
  double sum2 = 0.0;
  for (Eigen::Index iy = 0; iy < y.size(); ++iy) {
    for (Eigen::Index ix = 0; ix < x.size(); ++ix) {
      if (x(ix) < 0.3 || x(ix) > 1.1 || y(iy) < 0.2 || y(iy) > 0.4) continue;
      const double e = cure(iy * x.size() + ix) - s.setpoint.cure;
      sum2 += e * e;
      out.max = std::max(out.max, std::abs(e));
      ++out.cells;
    }
  }
  out.rms = std::sqrt(sum2 / out.cells);
  return out;
}

ScenarioRun RunMpc(const std::string& name, config::Scenario& s) {
  s = config::LoadScenarioFile(CURESIM_SOURCE_DIR "/scenarios/" + name + ".yaml",
                               {{"estimator.type=perfect"}, {"controller.type=mpc"}});
  return RunScenario(s);
}

void ExpectEveryPassScannedWithoutFallback(const config::Scenario& s, const ScenarioRun& run) {
  EXPECT_EQ(run.outcome.reason, loop::EndReason::kReachedEnd);
  EXPECT_EQ(run.outcome.fallback_steps, 0);
  EXPECT_EQ(run.outcome.final_state.path.pass, s.actuator.path.count - 1);
  EXPECT_EQ(run.history.power.back(), 0.0);
}

TEST(MpcPanelScenario, UniformPanelInteriorOnTarget) {
  // Measured 0.0063 RMS, 0.0115 max (the open loop: 0.0189, 0.0579).
  config::Scenario s;
  const ScenarioRun run = RunMpc("panel-2d", s);
  ExpectEveryPassScannedWithoutFallback(s, run);
  const Interior interior = InteriorDeviation(s, run);
  ASSERT_EQ(interior.cells, 80 * 20);
  EXPECT_LE(interior.rms, 0.01);
  EXPECT_LE(interior.max, 0.04);
}

TEST(MpcPanelScenario, UnevenPanelInteriorWithinTheRasterLimit) {
  // Measured 0.0140 RMS, 0.0620 max (the open loop: 0.0521, 0.1072); the plan's own least-squares
  // optimum for this path is 0.013-0.014 RMS, 0.061-0.064 max (docs/mpc.md section 12).
  config::Scenario s;
  const ScenarioRun run = RunMpc("panel-2d-uneven", s);
  ExpectEveryPassScannedWithoutFallback(s, run);
  const Interior interior = InteriorDeviation(s, run);
  EXPECT_LE(interior.rms, 0.015);
  EXPECT_LE(interior.max, 0.065);
}

}  // namespace
}  // namespace curesim::runner
