// The DEKF's reduced cell model: its Jacobians against central differences of the model itself,
// and the model against the truth plant where the plant's cells do not interact.
#include "curesim/estimation/dekf_cell_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "curesim/plant/curing_plant.hpp"
#include "curesim/plant/physics.hpp"
#include "curesim/plant/small_argument_exp.hpp"

namespace curesim::estimation {
namespace {

// PredictCells' paths this processor can run: the two-lane one always, the four-lane AVX one
// where it has AVX2.
std::vector<common::SimdPath> PathsOfThisProcessor() {
  if (common::HasAvx2()) return {common::SimdPath::kSse2, common::SimdPath::kAvx2};
  return {common::SimdPath::kSse2};
}

struct Case {
  const char* name;
  bool bleaching;
  double conduction_k;  // per substep
  double power_w;
};

class DekfCellModelJacobian : public ::testing::TestWithParam<Case> {};

TEST_P(DekfCellModelJacobian, AgreesWithCentralDifferences) {
  const Case c = GetParam();
  config::Scenario s;
  s.material.bleaching = c.bleaching;
  const DekfCellModel model(s);
  const int j = 70;  // x = 0.705 m
  const double x_j = model.cell_centres()[j];
  // Five substeps of a source passing 2 cm before the cell at 0.2 m/s.
  std::vector<double> flux;
  for (int k = 0; k < 5; ++k)
    flux.push_back(model.UnitPhotonFlux(x_j - 0.02 + 0.002 * k, c.power_w)[j]);
  const CellDrive drive{flux, 0.01, c.conduction_k};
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
  // The thermal gain's sensitivity, at the model's gain and at one 10 % above it.
  for (const double gain : {model.thermal_gain(), 1.1 * model.thermal_gain()}) {
    const double h_gain = 1e-5 * gain;
    const Eigen::Vector3d fd_gain = (model.Predict(x0, eta0, drive, gain + h_gain).state -
                                     model.Predict(x0, eta0, drive, gain - h_gain).state) /
                                    (2.0 * h_gain);
    const CellPrediction at_gain = model.Predict(x0, eta0, drive, gain);
    for (int r = 0; r < 3; ++r) {
      EXPECT_NEAR(at_gain.gain_sensitivity[r], fd_gain[r], 1e-8 * (1.0 + std::abs(fd_gain[r])))
          << "d x'[" << r << "] / d G at G = " << gain;
    }
  }
  if (c.power_w > 0.0) {
    // The case exercises the kinetics: the cell reacts and heats noticeably.
    EXPECT_GT(p.gain_sensitivity[kTemperature], 1e-3);
    EXPECT_LT(p.state[kMonomer], 0.69);
    EXPECT_GT(std::abs(p.sensitivity[kTemperature]), 0.01);
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, DekfCellModelJacobian,
                         ::testing::Values(Case{"Bleaching", true, 2e-3, 300.0},
                                           Case{"NoBleaching", false, 2e-3, 300.0},
                                           Case{"HalfPowerNoConduction", true, 0.0, 150.0},
                                           Case{"LampOff", true, -1e-3, 0.0}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return info.param.name;
                         });

// Without conduction the plant's cells are independent, and the reduced model with the true eta
// is the plant's kinetics and heat balance: one control interval agrees to round-off.
TEST(DekfCellModel, EqualsThePlantWhenCellsDoNotInteract) {
  config::Scenario s;
  s.material.conductivity = 0.0;
  s.target.absorption = {{0.0, 1.4}, {0.6, 1.4}};
  const plant::CuringPlant plant(s);
  const DekfCellModel model(s);
  plant::PlantState state = plant.Initial();
  state.source_position_m = 0.5;
  state.monomer.setConstant(0.8);
  state.dose.setConstant(0.03);
  state.temperature.setConstant(299.0);
  const signals::ActuatorInput input{250.0, 0.15};
  plant::PlantState after = state;
  for (int k = 0; k < 5; ++k) after = plant.Step(after, input, 0.01);

  for (const int j : {45, 50, 55, 60}) {
    std::vector<double> flux;
    for (int k = 0; k < 5; ++k) {
      flux.push_back(model.UnitPhotonFlux(0.5 + (k + 0.5) * 0.15 * 0.01, 250.0)[j]);
    }
    const CellDrive drive{flux, 0.01, 0.0};
    const CellPrediction p =
        model.Predict(CellState(state.monomer[j], state.dose[j], state.temperature[j]),
                      plant.absorption()[j], drive);
    EXPECT_NEAR(p.state[kMonomer], after.monomer[j], 1e-14) << j;
    EXPECT_NEAR(p.state[kDose], after.dose[j], 1e-14) << j;
    EXPECT_NEAR(p.state[kTemperature], after.temperature[j], 1e-11) << j;
  }
}

// All cells at once are each cell on its own, bit for bit: more cells than a chunk, of different
// states, lit, dark for part of the interval (the lamp switched off after two substeps, so that a
// pair of cells is lit and dark in one substep) and dark throughout, with and without the thermal
// gain's sensitivity; 5 substeps (a frame's) and 20 (more than PredictCells keeps on the stack).
// Both of PredictCells' paths, the two-lane one and, on a processor with AVX2, the four-lane one.
class PredictCellsIsEachCellsPredict : public ::testing::TestWithParam<int> {};

TEST_P(PredictCellsIsEachCellsPredict, ForSubsteps) {
  const config::Scenario s;
  const DekfCellModel model(s);
  const int substeps = GetParam();
  const Eigen::Index n = 41;  // a chunk of 32 and one of 9: cell pairs and a single one
  std::vector<CellState> x(n);
  std::vector<double> eta(n);
  Eigen::VectorXd conduction(n);
  Eigen::MatrixXd flux = Eigen::MatrixXd::Zero(n, substeps);
  for (Eigen::Index j = 0; j < n; ++j) {
    x[j] = CellState(1.0 - 0.02 * j, 0.002 * j, 298.0 + 0.1 * j);
    eta[j] = 0.6 + 0.02 * j;
    conduction[j] = 1e-4 * (j - 20);
    const int lit_substeps = j % 7 == 6 ? 0 : (j % 2 == 0 ? substeps : 2);
    for (int k = 0; k < lit_substeps; ++k) {
      flux(j, k) = model.UnitPhotonFlux(0.7 + 0.002 * k, 300.0)[50 + j];
    }
  }
  for (const common::SimdPath path : PathsOfThisProcessor()) {
    for (const bool with_gain : {true, false}) {
      std::vector<CellPrediction> all(n);
      model.PredictCells(x, eta, {flux, 0.01, conduction}, 1.1 * model.thermal_gain(), with_gain,
                         all, path);
      for (Eigen::Index j = 0; j < n; ++j) {
        const std::vector<double> cell_flux(flux.row(j).begin(), flux.row(j).end());
        const CellPrediction one = model.Predict(x[j], eta[j], {cell_flux, 0.01, conduction[j]},
                                                 1.1 * model.thermal_gain(), with_gain);
        for (int r = 0; r < 3; ++r) {
          EXPECT_EQ(all[j].state[r], one.state[r]) << j;
          EXPECT_EQ(all[j].sensitivity[r], one.sensitivity[r]) << j;
          EXPECT_EQ(all[j].gain_sensitivity[r], one.gain_sensitivity[r]) << j;
          for (int k = 0; k < 3; ++k) EXPECT_EQ(all[j].jacobian(r, k), one.jacobian(r, k)) << j;
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(DekfCellModel, PredictCellsIsEachCellsPredict, ::testing::Values(5, 20));

// The same with every cell lit through every substep (the usual case), which on a processor with
// AVX2 takes the four-lane recursion, and one cell's flux high enough that its y leaves the
// series' range (the library's exp and expm1 in one lane).
TEST(DekfCellModel, PredictCellsOfCellsLitThroughoutIsEachCellsPredict) {
  const config::Scenario s;
  const DekfCellModel model(s);
  const int substeps = 5;
  const Eigen::Index n = 41;
  std::vector<CellState> x(n);
  std::vector<double> eta(n);
  Eigen::VectorXd conduction(n);
  Eigen::MatrixXd flux(n, substeps);
  for (Eigen::Index j = 0; j < n; ++j) {
    x[j] = CellState(1.0 - 0.02 * j, 0.002 * j, 298.0 + 0.1 * j);
    eta[j] = 0.6 + 0.02 * j;
    conduction[j] = 1e-4 * (j - 20);
    for (int k = 0; k < substeps; ++k) {
      flux(j, k) = model.UnitPhotonFlux(0.7 + 0.002 * k, 300.0)[50 + j];
    }
  }
  flux.row(5) *= 1e3;
  for (const common::SimdPath path : PathsOfThisProcessor()) {
    std::vector<CellPrediction> all(n);
    model.PredictCells(x, eta, {flux, 0.01, conduction}, model.thermal_gain(), true, all, path);
    for (Eigen::Index j = 0; j < n; ++j) {
      const std::vector<double> cell_flux(flux.row(j).begin(), flux.row(j).end());
      const CellPrediction one =
          model.Predict(x[j], eta[j], {cell_flux, 0.01, conduction[j]}, model.thermal_gain(), true);
      for (int r = 0; r < 3; ++r) {
        EXPECT_EQ(all[j].state[r], one.state[r]) << j;
        EXPECT_EQ(all[j].sensitivity[r], one.sensitivity[r]) << j;
        EXPECT_EQ(all[j].gain_sensitivity[r], one.gain_sensitivity[r]) << j;
        for (int k = 0; k < 3; ++k) EXPECT_EQ(all[j].jacobian(r, k), one.jacobian(r, k)) << j;
      }
    }
  }
}

// The conduction input is the plant's FTCS term, insulated ends included: with the lamp off and no
// losses, one plant step changes T by exactly that.
TEST(DekfCellModel, ConductionInputIsThePlantsFtcsTerm) {
  config::Scenario s;
  s.material.heat_loss = 0.0;
  const plant::CuringPlant plant(s);
  const DekfCellModel model(s);
  plant::PlantState state = plant.Initial();
  for (Eigen::Index j = 0; j < state.temperature.size(); ++j) {
    state.temperature[j] =
        298.0 + 3.0 * std::exp(-std::pow((plant.cell_centres()[j] - 0.05) / 0.03, 2));
  }
  const plant::PlantState after = plant.Step(state, {0.0, 0.0}, 0.01);
  const Eigen::VectorXd u = model.ConductionPerSubstep(state.temperature, 0.01);
  EXPECT_GT(u.cwiseAbs().maxCoeff(), 5e-4);  // the end cell included: the bump sits at x = 0.05 m
  for (Eigen::Index j = 0; j < u.size(); ++j) {
    EXPECT_NEAR(u[j], after.temperature[j] - state.temperature[j], 1e-12) << j;
  }
  s.estimator.dekf.conduction = false;
  EXPECT_EQ(DekfCellModel(s).ConductionPerSubstep(state.temperature, 0.01).cwiseAbs().maxCoeff(),
            0.0);
}

// Over several substeps a strip's input is computed in place, in one pass per substep: it equals
// the FTCS change of a separate field, substep by substep (MirrorLaplacian), summed and divided by
// the substeps, bit for bit.
TEST(DekfCellModel, StripConductionOverSubstepsIsTheSubsteppedFtcsBitForBit) {
  const config::Scenario s;
  const DekfCellModel model(s);
  const Eigen::Index n = s.target.cells;
  Eigen::VectorXd t(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    t[j] = 298.0 + 3.0 * std::exp(-std::pow((model.cell_centres()[j] - 0.3) / 0.05, 2)) +
           (j % 3 == 0 ? 0.01 : -0.02);
  }
  const double h = 0.01;
  const int substeps = 5;
  const double delta = s.material.conductivity * s.target.cells * s.target.cells /
                       (s.material.heat_capacity * s.target.length * s.target.length) * h;
  Eigen::VectorXd field = t, expected = Eigen::VectorXd::Zero(n), change(n);
  for (int k = 0; k < substeps; ++k) {
    for (Eigen::Index j = 0; j < n; ++j) change[j] = delta * plant::MirrorLaplacian(field, j);
    field += change;
    expected += change;
  }
  expected /= substeps;
  const Eigen::VectorXd u = model.ConductionPerSubstep(t, h, substeps);
  for (Eigen::Index j = 0; j < n; ++j) EXPECT_EQ(u[j], expected[j]) << j;
}

// A substep's bleaching decay e^-y is taken as 1 - y F(y) from the series for F (exact in exact
// arithmetic): over the series' range it is within 2 ulp of the library's exp(-y) (F within an
// ulp, y F <= 1/16, the subtraction's rounding half an ulp).
TEST(DekfCellModel, StepDecayFromTheBleachingFactorIsWithinTwoUlpOfExp) {
  double worst_ulp = 0.0;
  for (int k = 0; k <= 20000; ++k) {
    const double y = plant::kSmallArgument * k / 20000.0 * (k % 2 == 0 ? 1.0 : 1e-3);
    const double decay = 1.0 - y * plant::OneMinusExpOverYOfSmall(y);
    const double exact = std::exp(-y);
    const double ulp = std::nextafter(exact, 2.0) - exact;
    worst_ulp = std::max(worst_ulp, std::abs(decay - exact) / ulp);
  }
  EXPECT_LE(worst_ulp, 2.0);
}

TEST(DekfCellModel, PeakFractionIsOneUnderTheSourceAtFullPower) {
  const config::Scenario s;
  const DekfCellModel model(s);
  const double x_j = model.cell_centres()[70];
  EXPECT_NEAR(model.PeakFraction(model.UnitPhotonFlux(x_j, s.source.power_max)[70]), 1.0, 1e-12);
  // 1 / (1 + (s / d0)^2)^2 at s = 2 d0.
  EXPECT_NEAR(model.PeakFraction(model.UnitPhotonFlux(x_j + 0.1, s.source.power_max)[70]),
              1.0 / 25.0, 1e-12);
}

}  // namespace
}  // namespace curesim::estimation
