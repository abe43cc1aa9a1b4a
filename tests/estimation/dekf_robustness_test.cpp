// The DEKF on fine grids: its conduction input must be as stable as the plant's FTCS. Regression
// for `target.cells=1400` (1 mm cells), which failed with "non-finite monomer estimate" after
// ~71 s: the FTCS term of the estimates held over a whole camera interval is an explicit step of
// S h = 0.05 s, i.e. delta_interval = 5 x 0.134 = 0.67 > 1/2, so the estimates' checkerboard mode
// grew ~1.65x per frame (the temperature gain ~0.017 cannot damp it) until it overflowed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "curesim/config/load.hpp"
#include "curesim/estimation/dekf_estimator.hpp"
#include "curesim/loop/blocks.hpp"
#include "curesim/loop/closed_loop.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "curesim/plant/ir_camera.hpp"
#include "curesim/runner/run_scenario.hpp"
#include "support/config_helpers.hpp"

namespace curesim::estimation {
namespace {

using testing::SourcePath;

// Delegates to the DEKF, and records the worst temperature-estimate error against the plant truth
// the loop wires to it.
class WatchingEstimator : public loop::Estimator {
 public:
  explicit WatchingEstimator(const DekfEstimator& dekf) : dekf_(dekf) {}
  Memory Initial(const loop::EstimatorInputs& inputs) const override {
    return Watch(dekf_.Initial(inputs.frame), inputs);
  }
  Memory Update(const Memory& memory, const loop::EstimatorInputs& inputs) const override {
    return Watch(dekf_.Update(std::any_cast<const DekfState&>(memory), inputs.frame), inputs);
  }
  const signals::Estimate& EstimateOf(const Memory& memory) const override {
    return std::any_cast<const DekfState&>(memory).estimate;
  }
  double worst_temperature_error() const { return worst_; }
  bool all_finite() const { return finite_; }
  int frames() const { return frames_; }

 private:
  DekfState Watch(DekfState state, const loop::EstimatorInputs& inputs) const {
    ++frames_;
    finite_ = finite_ && state.AllFinite();
    for (Eigen::Index j = 0; j < inputs.frame.temperature.size(); ++j) {
      const double error = state.cells[j].state[kTemperature] - inputs.truth.temperature[j];
      worst_ = std::isfinite(error) ? std::max(worst_, std::abs(error)) : INFINITY;
    }
    return state;
  }
  const DekfEstimator& dekf_;
  mutable double worst_ = 0.0;
  mutable bool finite_ = true;
  mutable int frames_ = 0;
};

// The failure at small cost: 100 cells of 1 mm (the bug report's width) on a 0.1 m panel, the
// filter on the same 1 mm cells (estimator.dekf.cell_size; by default it would group them into
// 1 cm cells), the source crawling at 1 mm/s, 5 s (100 frames; before the fix the estimates' error
// had grown by ~1.65^100 by then). Every temperature estimate stays within a few camera sigmas of
// the truth.
TEST(DekfRobustness, TemperatureEstimatesStayBoundedOnOneMillimetreCells) {
  const config::Scenario s = config::LoadScenarioFile(SourcePath("scenarios/uniform-low.yaml"),
                                                      {{"target.length=0.1"},
                                                       {"target.cells=100"},
                                                       {"actuator.x_start=0.02"},
                                                       {"actuator.x_end=0.08"},
                                                       {"controller.type=open_loop"},
                                                       {"controller.velocity=0.001"},
                                                       {"time.t_end=5"},
                                                       {"estimator.dekf.cell_size=0.001"}});
  ASSERT_EQ(s.estimator.type, config::EstimatorType::kDekf);
  ASSERT_EQ(config::DekfCellGroup(s), 1);
  const plant::CuringPlant plant(s);
  const plant::IrCamera camera(s.sensor.noise_std);
  const DekfEstimator dekf(s);
  const WatchingEstimator watching(dekf);
  const auto controller = runner::MakeController(s);
  loop::HistoryRecorder recorder(plant.cell_centres(), plant.absorption());
  loop::RunOutcome outcome{};
  ASSERT_NO_THROW(outcome =
                      loop::RunClosedLoop(s, {plant, camera, watching, *controller}, recorder));
  EXPECT_EQ(outcome.reason, loop::EndReason::kTimeLimit);
  EXPECT_GE(watching.frames(), 100);
  EXPECT_TRUE(watching.all_finite());
  // Camera noise 0.1 K: 1 K is ten sigmas; the stable filter stays near 0.3 K.
  EXPECT_LT(watching.worst_temperature_error(), 1.0);
  RecordProperty("worst_temperature_error_k", std::to_string(watching.worst_temperature_error()));
}

// The mechanism itself: over one camera interval (5 substeps of 0.01 s) at 1 mm cells, the
// conduction input never amplifies the grid's fastest mode, a checkerboard, whereas the FTCS term
// held over the interval overshoots it (1 - 4 x 0.67 = -1.68).
TEST(DekfRobustness, ConductionInputOverAnIntervalDampsTheCheckerboardOnFineCells) {
  config::Scenario s;
  s.target.cells = 1400;  // 1 mm
  const DekfCellModel model(s);
  const Eigen::Index n = s.target.cells;
  Eigen::VectorXd t(n);
  for (Eigen::Index j = 0; j < n; ++j) t[j] = 298.0 + (j % 2 == 0 ? 0.1 : -0.1);
  const int substeps = 5;
  const double h = 0.01;
  const Eigen::VectorXd held = model.ConductionPerSubstep(t, h);  // the FTCS term of t
  const Eigen::VectorXd u = model.ConductionPerSubstep(t, h, substeps);
  const double amplitude = (t.array() - 298.0).abs().maxCoeff();
  const double after = ((t + substeps * u).array() - 298.0).abs().maxCoeff();
  const double after_held = ((t + substeps * held).array() - 298.0).abs().maxCoeff();
  EXPECT_LT(after, amplitude);
  EXPECT_GT(after_held, 1.5 * amplitude);
  // One substep is the plant's FTCS term, unchanged.
  EXPECT_EQ(model.ConductionPerSubstep(t, h, 1), held);
}

}  // namespace
}  // namespace curesim::estimation
