// The plant on a panel with cells across: the 2-D Lambertian kernel, the 5-point FTCS, the raster
// path, the bilinear absorption map, and the strip (one cell across) against the 1-D plant as it
// was written before panels existed, bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "curesim/plant/actuator_limits.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "curesim/plant/grid.hpp"
#include "curesim/plant/raster_path.hpp"
#include "support/panel_scenario.hpp"

namespace curesim::plant {
namespace {

// A 0.4 x 0.2 m panel of 40 x 20 cells, scanned in three passes over 0.1-0.3 m.
config::Scenario SmallPanel() {
  config::Scenario s = testing::PanelScenario({0.4, 40, 0.2, 20, 0.1, 0.3, 0.05, 0.05, 3});
  s.target.absorption = {{0.0, 0.4}, {0.8, 1.2, 1.0, 1.4}, {0.0, 0.2}};  // a 2 x 2 map
  return s;
}

TEST(PanelKernel, IntegratesToThePowerOverThePlane) {
  // The integral of d0^2 / (pi (r^2 + d0^2)^2) over the plane is 1; the square of half side 4 m
  // misses 1 - d0^2 pi / (pi 16) ~ d0^2 / 16 = 1.6e-4 of it (the tail beyond radius R is
  // d0^2 / (R^2 + d0^2)), and the midpoint rule on 2 mm cells is exact to 1e-5.
  const double d0 = 0.05, half = 4.0, h = 0.002;
  const int n = static_cast<int>(2 * half / h);
  const Eigen::VectorXd x = CellCentres(2 * half, n);
  const Eigen::VectorXd irradiance = LambertianIrradiance(x, x, half, half, 1.0, d0);
  const double integral = irradiance.sum() * h * h;
  EXPECT_NEAR(integral, 1.0, 3e-4);
  EXPECT_GT(integral, 0.999);
}

TEST(PanelKernel, IsSymmetricAboutTheSourceAndEqualsTheStripKernelOnItsRow) {
  Eigen::VectorXd x(5), y(3);
  x << 0.1, 0.2, 0.3, 0.4, 0.5;
  y << 0.2, 0.3, 0.4;
  const Eigen::VectorXd field = LambertianIrradiance(x, y, 0.3, 0.3, 250.0, 0.05);
  const auto at = [&](int i, int j) { return field[i * 5 + j]; };
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 5; ++j) {
      // Point symmetry about (0.3, 0.3), to the round-off of the grid's decimal points.
      EXPECT_NEAR(at(i, j), at(2 - i, 4 - j), 1e-14 * at(i, j));
      EXPECT_NEAR(at(i, j), at(i, 4 - j), 1e-14 * at(i, j));
    }
  }
  // Swapping the axes: the cell 0.1 m along x from the source equals the one 0.1 m along y.
  EXPECT_NEAR(at(1, 2 + 1), at(1 + 1, 2), 1e-14 * at(1, 3));
  const Eigen::VectorXd strip = LambertianIrradiance(x, 0.3, 250.0, 0.05);
  for (int j = 0; j < 5; ++j) EXPECT_EQ(at(1, j), strip[j]) << "bit for bit, cell " << j;
}

TEST(AbsorptionMap, InterpolatesBilinearlyAndHoldsBeyondItsEdges) {
  config::Profile map{{0.1, 0.3}, {1.0, 2.0, 3.0, 5.0}, {0.0, 0.2}};  // rows y = 0, 0.2
  Eigen::VectorXd x(4), y(3);
  x << 0.0, 0.1, 0.15, 0.4;
  y << 0.0, 0.05, 0.3;
  const Eigen::VectorXd eta = EvaluateAbsorption(map, x, y);
  ASSERT_EQ(eta.size(), 12);
  EXPECT_DOUBLE_EQ(eta[0], 1.0);                             // beyond x's start
  EXPECT_DOUBLE_EQ(eta[1], 1.0);                             // a node
  EXPECT_NEAR(eta[2], 1.25, 1e-15);                          // along x on row 0
  EXPECT_DOUBLE_EQ(eta[3], 2.0);                             // beyond x's end
  EXPECT_NEAR(eta[4 + 2], 0.75 * 1.25 + 0.25 * 3.5, 1e-15);  // inside: bilinear
  EXPECT_DOUBLE_EQ(eta[8 + 3], 5.0);                         // beyond both ends
  // A table in x is the same on every row.
  const Eigen::VectorXd table = EvaluateAbsorption({{0.1, 0.3}, {1.0, 2.0}}, x, y);
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(table.segment(i * 4, 4), EvaluateProfile({{0.1, 0.3}, {1.0, 2.0}}, x));
}

// The 1-D plant's step as it was before panels (and paths) existed: the strip must stay this.
PlantState StripStepAsBefore(const CuringPlant& plant, const config::Scenario& s,
                             const PlantState& state, const signals::ActuatorInput& input,
                             double dt_s) {
  const Eigen::VectorXd& x = plant.cell_centres();
  const Eigen::Index n = x.size();
  const double photon_energy = PhotonEnergyPerMole(s.source.wavelength);
  const double bleach = BleachRate(s.material), kappa = KineticFactor(s.material);
  const config::MaterialConfig& m = s.material;
  PlantState next = state;
  next.time_s = state.time_s + dt_s;
  next.source_position_m = state.source_position_m + input.velocity_mps * dt_s;
  next.energy_j = state.energy_j + input.power_w * dt_s;
  const double mid_position = state.source_position_m + 0.5 * input.velocity_mps * dt_s;
  Eigen::VectorXd heat_release = Eigen::VectorXd::Zero(n);
  if (input.power_w > 0.0) {
    const Eigen::VectorXd photon_flux =
        (plant.absorption().array() *
         LambertianIrradiance(x, mid_position, input.power_w, s.source.distance).array()) /
        photon_energy;
    for (Eigen::Index j = 0; j < n; ++j) {
      const double ip = photon_flux[j];
      const double exposure = ExposureOverStep(ip, state.dose[j], bleach, dt_s).exposure;
      next.monomer[j] = state.monomer[j] * std::exp(kappa * exposure);
      next.dose[j] = state.dose[j] + ip * dt_s;
      heat_release[j] = m.enthalpy * m.monomer_initial * (state.monomer[j] - next.monomer[j]);
    }
  }
  const double dx = plant.cell_width();
  const double diffusion = m.conductivity * dt_s / (m.heat_capacity * dx * dx);
  const double loss = m.heat_loss * dt_s / m.heat_capacity;
  const Eigen::VectorXd& t = state.temperature;
  double lost = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double excess = t[j] - m.ambient_temperature;
    next.temperature[j] = t[j] + diffusion * MirrorLaplacian(t, j) - loss * excess +
                          heat_release[j] / m.heat_capacity;
    lost += m.heat_loss * excess;
  }
  next.heat_lost_j_per_m2 = state.heat_lost_j_per_m2 + lost * dx * dt_s;
  return next;
}

TEST(PanelPlant, OneCellAcrossIsTheStripPlantBitForBit) {
  config::Scenario s;
  s.target.absorption = {{0.0, 0.6, 0.7, 1.4}, {1.0, 0.6, 1.4, 1.0}};
  s.target.width = 0.3;  // any width: the strip lies under the path
  const CuringPlant plant(s);
  const ActuatorLimits limits(s);
  PlantState state = plant.Initial(), reference = plant.Initial();
  signals::ActuatorInput applied;
  bool finished = false;
  for (int k = 0; k < 400 && !finished; ++k) {
    // Full power at 0.2 m/s, then power off at x_end: the run's shape, dwell and stop included.
    const bool at_end = state.source_position_m >= s.actuator.x_end - kArrivalTolerance_m;
    const signals::ActuatorInput command =
        limits.Saturate(at_end ? signals::ActuatorInput{} : signals::ActuatorInput{280.0, 0.2},
                        applied, state.source_position_m, state.path);
    finished = limits.Finished(command, state.source_position_m, state.path);
    for (int i = 0; i < 5; ++i) {
      state = plant.Step(state, command, 0.01);
      reference = StripStepAsBefore(plant, s, reference, command, 0.01);
    }
    applied = command;
  }
  ASSERT_TRUE(finished);
  EXPECT_EQ(state.source_position_m, reference.source_position_m);
  EXPECT_EQ(state.monomer, reference.monomer);
  EXPECT_EQ(state.dose, reference.dose);
  EXPECT_EQ(state.temperature, reference.temperature);
  EXPECT_EQ(state.heat_lost_j_per_m2, reference.heat_lost_j_per_m2);
  EXPECT_GT(1.0 - state.monomer.minCoeff(), 0.3);  // the scan cured the strip
}

// cos(p pi x / L) cos(q pi y / W) with insulated edges is an eigenvector of the 5-point FTCS
// operator: per step it is multiplied by
//   g = 1 - dt / rho_c (lambda (4 / dx^2 sin^2(p pi / (2 N_x)) + 4 / dy^2 sin^2(q pi / (2 N_y))) +
//   h).
TEST(PanelPlant, ACosineModeDecaysAtTheDiscreteFivePointRate) {
  config::Scenario s = SmallPanel();
  s.material.conductivity = 2.0e4;
  const CuringPlant plant(s);
  const int nx = s.target.cells, ny = s.target.cells_across, p = 2, q = 3;
  const double dx = s.target.length / nx, dy = s.target.width / ny, dt = 0.01;
  const config::MaterialConfig& m = s.material;
  const Eigen::VectorXd& x = plant.cell_centres();
  const Eigen::VectorXd& y = plant.row_centres();
  Eigen::VectorXd shape(nx * ny);
  for (int i = 0; i < ny; ++i) {
    for (int j = 0; j < nx; ++j) {
      shape[i * nx + j] = std::cos(p * std::numbers::pi * x[j] / s.target.length) *
                          std::cos(q * std::numbers::pi * y[i] / s.target.width);
    }
  }
  PlantState state = plant.Initial();
  state.temperature = (m.ambient_temperature + 2.0 * shape.array()).matrix();
  const int steps = 100;
  for (int k = 0; k < steps; ++k) state = plant.Step(state, {0.0, 0.0}, dt);
  const double sx = std::sin(p * std::numbers::pi / (2.0 * nx));
  const double sy = std::sin(q * std::numbers::pi / (2.0 * ny));
  const double rate =
      m.conductivity * (4.0 / (dx * dx) * sx * sx + 4.0 / (dy * dy) * sy * sy) + m.heat_loss;
  const double amplitude = 2.0 * std::pow(1.0 - dt * rate / m.heat_capacity, steps);
  const Eigen::VectorXd excess = (state.temperature.array() - m.ambient_temperature).matrix();
  EXPECT_LT((excess - amplitude * shape).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(amplitude, 2.0 * 0.8);  // not vacuous: the mode decayed by more than 20 %
}

// Drives the panel's plant through its whole raster with the limits, at full speed and power
// along the passes and the power off at each pass end, as the open loop does.
struct RasterRun {
  PlantState state;
  std::vector<PlantState> records;  // at each control step
  bool finished = false;
};
RasterRun RunRaster(const config::Scenario& s, double power_w) {
  const CuringPlant plant(s);
  const ActuatorLimits limits(s);
  RasterRun run{plant.Initial(), {}, false};
  signals::ActuatorInput applied;
  for (int k = 0; k < 2000 && !run.finished; ++k) {
    run.records.push_back(run.state);
    const PlantState& at = run.state;
    const bool pass_end = plant.path().AtPassEnd(at.source_position_m, at.path);
    const signals::ActuatorInput command =
        limits.Saturate(pass_end ? signals::ActuatorInput{} : signals::ActuatorInput{power_w, 0.2},
                        applied, at.source_position_m, at.path);
    run.finished = limits.Finished(command, at.source_position_m, at.path);
    if (run.finished) break;
    for (int i = 0; i < 5; ++i) run.state = plant.Step(run.state, command, 0.01);
    applied = command;
  }
  return run;
}

// StepInto computes each cell's photon flux inline: from rest (dose 0) the step's dose is
// PhotonFlux(...) dt, so the two agree bit for bit; and a state stepped into twice, the second
// time with stale values from the first, equals Step's, with the power on and off.
TEST(PanelPlant, StepIntoIsStepAndItsFluxIsPhotonFluxBitForBit) {
  const config::Scenario s = SmallPanel();
  const CuringPlant plant(s);
  const PlantState start = plant.Initial();
  const signals::ActuatorInput lit{250.0, 0.2};
  const double dt = 0.01;
  const PathPoint mid =
      plant.path().Midway(start.source_position_m, start.path, lit.velocity_mps, lit.power_w, dt);
  const Eigen::VectorXd flux =
      PhotonFlux(plant.absorption(), plant.cell_centres(), plant.row_centres(), mid.x_m, mid.y_m,
                 lit.power_w, s.source.distance, PhotonEnergyPerMole(s.source.wavelength));
  PlantState next;
  plant.StepInto(start, lit, dt, next);
  EXPECT_EQ(next.dose, (flux * dt).eval());

  PlantState reused = next;
  for (const signals::ActuatorInput& input : {lit, signals::ActuatorInput{}}) {
    const PlantState expected = plant.Step(next, input, dt);
    plant.StepInto(next, input, dt, reused);
    EXPECT_EQ(reused.time_s, expected.time_s);
    EXPECT_EQ(reused.source_position_m, expected.source_position_m);
    EXPECT_EQ(reused.path.y_m, expected.path.y_m);
    EXPECT_EQ(reused.monomer, expected.monomer);
    EXPECT_EQ(reused.dose, expected.dose);
    EXPECT_EQ(reused.temperature, expected.temperature);
    EXPECT_EQ(reused.energy_j, expected.energy_j);
    EXPECT_EQ(reused.heat_lost_j_per_m2, expected.heat_lost_j_per_m2);
  }
}

TEST(PanelPlant, EnergyBalanceClosesOverARasterScan) {
  const config::Scenario s = SmallPanel();
  const RasterRun run = RunRaster(s, 250.0);
  ASSERT_TRUE(run.finished);
  const config::MaterialConfig& m = s.material;
  const double area = (s.target.length / s.target.cells) * (s.target.width / s.target.cells_across);
  const double stored =
      m.heat_capacity * (run.state.temperature.array() - m.ambient_temperature).sum() * area;
  const double released =
      m.enthalpy * m.monomer_initial * (1.0 - run.state.monomer.array()).sum() * area;
  ASSERT_GT(released, 0.0);
  ASSERT_GT(run.state.heat_lost_j_per_m2, 0.01 * released);
  EXPECT_NEAR(stored + run.state.heat_lost_j_per_m2, released, 1e-6 * released);
}

TEST(RasterPath, PositionsAndArcLengthFollowThePasses) {
  const config::Scenario s = SmallPanel();
  const RasterPath path(s);
  ASSERT_EQ(path.passes(), 3);
  EXPECT_NEAR(path.Length(), 3 * 0.2 + 2 * 0.05, 1e-15);
  const auto expect_point = [&](double arc, double x, double y) {
    const PathPoint p = path.At(arc);
    EXPECT_NEAR(p.x_m, x, 1e-12) << "s = " << arc;
    EXPECT_NEAR(p.y_m, y, 1e-12) << "s = " << arc;
  };
  expect_point(0.0, 0.1, 0.05);
  expect_point(0.15, 0.25, 0.05);  // along pass 0, forward
  expect_point(0.22, 0.3, 0.07);   // in turn 0, at x_end
  expect_point(0.3, 0.25, 0.1);    // along pass 1, back
  expect_point(0.45, 0.1, 0.1);    // end of pass 1
  expect_point(0.47, 0.1, 0.12);   // in turn 1, at x_start
  expect_point(0.7, 0.3, 0.15);    // end of the path
  expect_point(9.0, 0.3, 0.15);    // clamped

  // The plant's integrated position is the path's point at its arc length at every step, the
  // turns are made with the lamp off, and the scan ends at the end of the last pass.
  const RasterRun run = RunRaster(s, 200.0);
  ASSERT_TRUE(run.finished);
  for (const PlantState& r : run.records) {
    const PathPoint p = path.At(r.path.arc_m);
    ASSERT_NEAR(r.source_position_m, p.x_m, 1e-9) << "t = " << r.time_s;
    ASSERT_NEAR(r.path.y_m, p.y_m, 1e-9) << "t = " << r.time_s;
  }
  EXPECT_NEAR(run.state.path.arc_m, path.Length(), 1e-9);
  EXPECT_EQ(run.state.path.pass, 2);
  EXPECT_NEAR(run.state.source_position_m, 0.3, 1e-9);
  EXPECT_EQ(run.state.path.y_m, path.pass_y(2));  // landed on the pass's y exactly
  // The cure is highest under the passes: the rows under them (y = 0.055, 0.105, 0.155) are
  // cured more than the panel's edge rows (y = 0.005, 0.195), 4.5 cm beyond the outer passes.
  const int nx = s.target.cells;
  const auto cure_at = [&](int row, int column) {
    return 1.0 - run.state.monomer[row * nx + column];
  };
  for (int row : {5, 10, 15}) {
    EXPECT_GT(cure_at(row, 20), cure_at(0, 20)) << row;
    EXPECT_GT(cure_at(row, 20), cure_at(19, 20)) << row;
  }
}

TEST(RasterPath, AStripHasOnePassAlongItsCentreLine) {
  config::Scenario s;
  s.target.width = 0.3;
  const RasterPath path(s);
  ASSERT_EQ(path.passes(), 1);
  EXPECT_EQ(path.pass_y(0), 0.15);
  EXPECT_NEAR(path.Length(), 1.0, 1e-15);
  s.actuator.path.y = {0.1, 0.2};
  const RasterPath listed(s);
  ASSERT_EQ(listed.passes(), 2);
  EXPECT_EQ(listed.pass_y(1), 0.2);
  EXPECT_EQ(listed.PassEndX(1), s.actuator.x_start);
}

}  // namespace
}  // namespace curesim::plant
