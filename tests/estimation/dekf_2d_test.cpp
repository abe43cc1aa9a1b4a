// The DEKF on a panel: the cell model's Jacobians under a 2-D drive, its conduction input against
// the plant's 5-point FTCS, the total-variation fusion on the grid graph (against the 1-D DP, a
// slow exact solver and a piecewise constant field), and a small raster run against a patchy truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "curesim/config/scenario.hpp"
#include "curesim/estimation/dekf_cell_model.hpp"
#include "curesim/estimation/dekf_estimator.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "curesim/plant/grid.hpp"
#include "curesim/runner/run_scenario.hpp"
#include "support/panel_scenario.hpp"

namespace curesim::estimation {
namespace {

// 0.4 x 0.3 m of 1 cm cells, three passes 0.1 m apart along x 0.05-0.35 m, at the shipped
// panels' speed and power (docs/panels.md).
config::Scenario SmallPanel() {
  config::Scenario s = testing::PanelScenario(testing::kThreePassPanel);
  s.time.t_end = 20.0;
  s.controller.type = config::ControllerType::kOpenLoop;
  s.controller.velocity = 0.2;
  s.controller.power = 56.44;
  s.estimator.type = config::EstimatorType::kDekf;
  config::ModelFromTruth(s);
  return s;
}

// eta 0.7 over x 0.13-0.19, y 0.1-0.17 m and 1.3 over x 0.24-0.29, y 0.13-0.21 m, 1 elsewhere,
// with 2 cm ramps outside their edges.
config::Profile PatchyAbsorption() {
  const std::vector<double> xs{0.0, 0.11, 0.13, 0.19, 0.21, 0.22, 0.24, 0.29, 0.31, 0.4};
  const std::vector<double> ys{0.0, 0.08, 0.1, 0.11, 0.13, 0.17, 0.19, 0.21, 0.23, 0.3};
  std::vector<double> map;
  for (const double y : ys) {
    for (const double x : xs) {
      const bool low = x >= 0.13 && x <= 0.19 && y >= 0.1 && y <= 0.17;
      const bool high = x >= 0.24 && x <= 0.29 && y >= 0.13 && y <= 0.21;
      map.push_back(low ? 0.7 : (high ? 1.3 : 1.0));
    }
  }
  return {xs, map, ys};
}

TEST(DekfCellModel2d, JacobiansAgreeWithCentralDifferencesUnderASourceOffTheRow) {
  const config::Scenario s = SmallPanel();
  const DekfCellModel model(s);
  ASSERT_TRUE(model.is_panel());
  const Eigen::Index nx = model.columns();
  const Eigen::Index c = 12 * nx + 20;  // x = 0.205 m, y = 0.125 m
  const double x_j = model.cell_centres()[20];
  // Five substeps of a source passing 2 cm before the cell at 0.2 m/s, on a pass 5 cm off its row.
  std::vector<double> flux;
  for (int k = 0; k < 5; ++k) {
    flux.push_back(model.UnitPhotonFlux(x_j - 0.02 + 0.002 * k, 0.175, 300.0)[c]);
  }
  const double on_row = model.UnitPhotonFlux(x_j - 0.02, 0.125, 300.0)[c];
  EXPECT_LT(flux[0], 0.5 * on_row);  // the source off the row: the 2-D kernel
  EXPECT_GT(flux[0], 0.1 * on_row);
  // The conduction input of a field with curvature along and across, at the cell.
  Eigen::VectorXd t(model.columns() * model.rows());
  for (Eigen::Index i = 0; i < model.rows(); ++i) {
    for (Eigen::Index j = 0; j < nx; ++j) {
      t[i * nx + j] = 298.0 + 2.0 * std::exp(-std::pow((model.cell_centres()[j] - 0.2) / 0.03, 2) -
                                             std::pow((model.row_centres()[i] - 0.14) / 0.02, 2));
    }
  }
  const double u = model.ConductionPerSubstep(t, 0.01, 5)[c];
  EXPECT_GT(std::abs(u), 1e-4);
  const CellDrive drive{flux, 0.01, u};
  const CellState x0(0.7, 0.05, 301.0);
  const double eta0 = 0.8;
  const CellPrediction p = model.Predict(x0, eta0, drive);
  const Eigen::Vector3d step(1e-6, 1e-6, 1e-4);
  for (int i = 0; i < 3; ++i) {
    CellState up = x0, down = x0;
    up[i] += step[i];
    down[i] -= step[i];
    const Eigen::Vector3d fd =
        (model.Predict(up, eta0, drive).state - model.Predict(down, eta0, drive).state) /
        (2.0 * step[i]);
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(p.jacobian(r, i), fd[r], 1e-7 * (1.0 + std::abs(fd[r])))
          << "d x'[" << r << "] / d x[" << i << "]";
    }
  }
  const double h_eta = 1e-6;
  const Eigen::Vector3d fd_eta = (model.Predict(x0, eta0 + h_eta, drive).state -
                                  model.Predict(x0, eta0 - h_eta, drive).state) /
                                 (2.0 * h_eta);
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(p.sensitivity[r], fd_eta[r], 1e-7 * (1.0 + std::abs(fd_eta[r])))
        << "d x'[" << r << "] / d eta";
  }
  const double gain = model.thermal_gain();
  const Eigen::Vector3d fd_gain = (model.Predict(x0, eta0, drive, 1.00001 * gain).state -
                                   model.Predict(x0, eta0, drive, 0.99999 * gain).state) /
                                  (2e-5 * gain);
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(p.gain_sensitivity[r], fd_gain[r], 1e-8 * (1.0 + std::abs(fd_gain[r])))
        << "d x'[" << r << "] / d G";
  }
  // The case exercises the kinetics.
  EXPECT_LT(p.state[kMonomer], 0.699);
  EXPECT_GT(std::abs(p.sensitivity[kTemperature]), 1e-3);
}

// With the lamp off and no losses one plant step changes T by the plant's 5-point FTCS term; the
// filter's conduction input over one substep is that term, edges (mirror cells) included.
TEST(DekfCellModel2d, ConductionInputIsThePlantsFivePointFtcs) {
  config::Scenario s = SmallPanel();
  s.material.heat_loss = 0.0;
  config::ModelFromTruth(s);
  const plant::CuringPlant plant(s);
  const DekfCellModel model(s);
  plant::PlantState state = plant.Initial();
  const Eigen::Index nx = model.columns();
  for (Eigen::Index i = 0; i < model.rows(); ++i) {
    for (Eigen::Index j = 0; j < nx; ++j) {
      // A bump at a corner and a ridge across the rows.
      state.temperature[i * nx + j] =
          298.0 +
          3.0 * std::exp(-std::pow((model.cell_centres()[j] - 0.02) / 0.03, 2) -
                         std::pow((model.row_centres()[i] - 0.01) / 0.03, 2)) +
          std::exp(-std::pow((model.row_centres()[i] - 0.2) / 0.02, 2));
    }
  }
  const plant::PlantState after = plant.Step(state, {0.0, 0.0}, 0.01);
  const Eigen::VectorXd u = model.ConductionPerSubstep(state.temperature, 0.01);
  EXPECT_GT(u.cwiseAbs().maxCoeff(), 5e-4);
  double worst = 0.0;
  for (Eigen::Index c = 0; c < u.size(); ++c) {
    worst = std::max(worst, std::abs(u[c] - (after.temperature[c] - state.temperature[c])));
  }
  EXPECT_LT(worst, 1e-12);
  // Across alone: a field that varies along y only still conducts.
  Eigen::VectorXd ridge(u.size());
  for (Eigen::Index c = 0; c < u.size(); ++c) {
    ridge[c] = 298.0 + std::exp(-std::pow((model.row_centres()[c / nx] - 0.2) / 0.02, 2));
  }
  EXPECT_GT(model.ConductionPerSubstep(ridge, 0.01).cwiseAbs().maxCoeff(), 1e-4);
}

// A small raster over a panel with a patch of low and one of high absorption, each across two
// passes: at the end, the fused eta on the interior cells (0.05 m in from the scanned area,
// which all three passes have passed) is within 10 % of the truth, on three seeds of the camera
// noise (seed 1: 7.1 %).
TEST(Dekf2dPanel, EstimatesAPatchyAbsorptionWithinTenPercent) {
  config::Scenario s = SmallPanel();
  s.target.absorption = PatchyAbsorption();
  ASSERT_TRUE(config::ValidateScenario(s).empty());
  for (const int seed : {1, 2, 3}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    s.seed = seed;
    const runner::ScenarioRun run = runner::RunScenario(s);
    ASSERT_EQ(run.outcome.reason, loop::EndReason::kReachedEnd);
    const loop::RunHistory& h = run.history;
    const std::span<const double> eta = h.LastFrame(h.estimate_absorption);
    ASSERT_EQ(eta.size(), h.cells());
    double worst = 0.0, sum_sq = 0.0, worst_x = 0.0, worst_y = 0.0, worst_truth = 0.0;
    int cells = 0, low = 0, high = 0;
    for (std::size_t c = 0; c < h.cells(); ++c) {
      const double x = h.x[static_cast<Eigen::Index>(c % h.x.size())];
      const double y = h.y[static_cast<Eigen::Index>(c / h.x.size())];
      if (x < 0.1 || x > 0.3 || y < 0.1 || y > 0.2) continue;
      const double truth = h.absorption[static_cast<Eigen::Index>(c)];
      const double e = eta[c] / truth - 1.0;
      if (std::abs(e) > worst) {
        worst = std::abs(e);
        worst_x = x;
        worst_y = y;
        worst_truth = truth;
      }
      sum_sq += e * e;
      ++cells;
      low += truth < 0.75;
      high += truth > 1.25;
    }
    ASSERT_GT(low, 20);
    ASSERT_GT(high, 20);
    std::printf(
        "[ dekf 2d ] seed %d, %d interior cells: eta relative error max %.4f (x %.3f, y %.3f, eta "
        "%.3f), "
        "RMS %.4f\n",
        seed, cells, worst, worst_x, worst_y, worst_truth, std::sqrt(sum_sq / cells));
    EXPECT_LE(worst, 0.10);
    EXPECT_LE(run.metrics.estimate_cure_rms_error, 0.02);
  }
}

// On a plant grid of 5 mm cells the filter keeps 1 cm cells, blocks of 2 x 2 plant cells: each is
// initialised from its block's mean pixel, and a cell size that does not divide the rows is
// refused.
TEST(Dekf2dPanel, GroupsPlantCellsInBlocksAlongAndAcross) {
  config::Scenario s = SmallPanel();
  s.target.cells = 80;
  s.target.cells_across = 60;
  EXPECT_EQ(config::DekfCellGroup(s), 2);
  EXPECT_EQ(config::DekfCellGroupAcross(s), 2);
  ASSERT_TRUE(config::ValidateScenario(s).empty());
  const DekfEstimator dekf(s);
  ASSERT_EQ(dekf.model().columns(), 40);
  ASSERT_EQ(dekf.model().rows(), 30);
  signals::Measurement frame;
  frame.source_position_m = s.actuator.x_start;
  frame.source_position_y_m = 0.05;
  frame.temperature.resize(80 * 60);
  for (Eigen::Index c = 0; c < frame.temperature.size(); ++c) {
    frame.temperature[c] = 298.0 + 0.01 * (c % 80) + 0.1 * (c / 80);
  }
  const DekfState state = dekf.Initial(frame);
  ASSERT_EQ(state.cells.size(), 40u * 30u);
  ASSERT_EQ(state.estimate.absorption.size(), 80 * 60);
  const double r = std::pow(s.estimator.dekf.measurement_noise_std, 2) / 4.0;
  const double v = std::pow(s.estimator.dekf.initial_temperature_spread, 2) + r / 1200.0;
  const double mean = frame.temperature.mean();
  for (const auto& [i, j] : std::vector<std::pair<int, int>>{{0, 0}, {7, 13}, {29, 39}}) {
    const double block = 298.0 + 0.01 * (2 * j + 0.5) + 0.1 * (2 * i + 0.5);
    EXPECT_NEAR(state.cells[i * 40 + j].state[kTemperature], (block * v + mean * r) / (v + r), 1e-9)
        << i << ", " << j;
  }
  // The cells passed at the first frame: within d0 = 0.05 m of the first pass, behind x_start.
  EXPECT_TRUE(state.passed[0 * 40 + 4]);    // x 0.045, y 0.005
  EXPECT_FALSE(state.passed[0 * 40 + 5]);   // x 0.055
  EXPECT_TRUE(state.passed[9 * 40 + 0]);    // y 0.095
  EXPECT_FALSE(state.passed[10 * 40 + 0]);  // y 0.105
  s.estimator.dekf.cell_size = 0.04;        // 8 plant cells: divides 80, not 60
  const std::vector<config::ConfigIssue> issues = config::ValidateScenario(s);
  ASSERT_EQ(issues.size(), 1u);
  EXPECT_EQ(issues[0].key_path, "estimator.dekf.cell_size");
}

// The same patchy panel on 5 mm plant cells, the filter on 1 cm blocks: the estimate
// interpolated back to the plant's cells is within 10 % on the interior.
TEST(Dekf2dPanel, EstimatesThePatchyPanelFromBlocksOfFinerCells) {
  config::Scenario s = SmallPanel();
  s.target.cells = 80;
  s.target.cells_across = 60;
  s.target.absorption = PatchyAbsorption();
  const runner::ScenarioRun run = runner::RunScenario(s);
  ASSERT_EQ(run.outcome.reason, loop::EndReason::kReachedEnd);
  const loop::RunHistory& h = run.history;
  const std::span<const double> eta = h.LastFrame(h.estimate_absorption);
  double worst = 0.0;
  for (std::size_t c = 0; c < h.cells(); ++c) {
    const double x = h.x[static_cast<Eigen::Index>(c % h.x.size())];
    const double y = h.y[static_cast<Eigen::Index>(c / h.x.size())];
    if (x < 0.1 || x > 0.3 || y < 0.1 || y > 0.2) continue;
    worst = std::max(worst, std::abs(eta[c] / h.absorption[static_cast<Eigen::Index>(c)] - 1.0));
  }
  std::printf("[ dekf 2d ] 5 mm plant cells: eta relative error max %.4f\n", worst);
  EXPECT_LE(worst, 0.10);
}

}  // namespace
}  // namespace curesim::estimation
