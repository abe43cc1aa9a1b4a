// The truth plant against closed forms: stationary-source kinetics, FTCS heat modes, energy
// balance.
#include "curesim/plant/curing_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace curesim::plant {
namespace {

config::Scenario SmallScenario() {
  config::Scenario s;
  s.target.cells = 40;
  s.target.length = 0.4;
  s.actuator.x_start = 0.2;
  s.actuator.x_end = 0.3;
  s.target.absorption = {{0.0, 0.4}, {0.6, 1.4}};
  return s;
}

// Photon flux at cell j for a stationary source at x_start.
double PhotonFlux(const CuringPlant& plant, const config::Scenario& s, double power, int j) {
  const Eigen::VectorXd irradiance =
      LambertianIrradiance(plant.cell_centres(), s.actuator.x_start, power, s.source.distance);
  return plant.absorption()[j] * irradiance[j] / PhotonEnergyPerMole(s.source.wavelength);
}

PlantState Expose(const CuringPlant& plant, signals::ActuatorInput input, double dt, int steps) {
  PlantState state = plant.Initial();
  for (int i = 0; i < steps; ++i) state = plant.Step(state, input, dt);
  return state;
}

TEST(CuringPlant, PhotonEnergyAt365nmIs327744JPerMole) {
  EXPECT_NEAR(PhotonEnergyPerMole(365e-9), 327744.0, 1.0);
}

TEST(CuringPlant, PeakIrradianceIsPowerOverPiD0Squared) {
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(1, 0.7);
  const double peak = LambertianIrradiance(x, 0.7, 300.0, 0.05)[0];
  EXPECT_NEAR(peak, 300.0 / (std::numbers::pi * 0.05 * 0.05), 1e-9 * peak);
}

TEST(CuringPlant, LambertianIrradianceIntegratesToPowerOverTwoD0) {
  // Over an infinite line, the integral of d0^2 / (pi (s^2 + d0^2)^2) ds is 1 / (2 d0).
  const int n = 200001;
  const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(n, -20.0, 20.0);
  const double dx = 40.0 / (n - 1);
  const double integral = LambertianIrradiance(x, 0.0, 1.0, 0.05).sum() * dx;
  EXPECT_NEAR(integral, 1.0 / (2 * 0.05), 1e-6 * 10.0);
}

TEST(CuringPlant, StationarySourceWithBleachingMatchesClosedForm) {
  const config::Scenario s = SmallScenario();
  const CuringPlant plant(s);
  const double power = 200.0, dt = 0.01;
  const int steps = 700;
  const PlantState state = Expose(plant, {power, 0.0}, dt, steps);
  const double a = 0.5 * s.material.quantum_yield * s.material.absorptivity;
  const double t = steps * dt;
  for (int j : {5, 18, 20, 23, 35}) {
    const double ip = PhotonFlux(plant, s, power, j);
    // ln m = kappa sqrt(I_p) * integral_0^t exp(-a I_p tau) dtau
    const double log_m = plant.kappa() * std::sqrt(ip) * (-std::expm1(-a * ip * t)) / (a * ip);
    const double expected_cure = -std::expm1(log_m);
    EXPECT_NEAR(1.0 - state.monomer[j], expected_cure, 1e-9 * expected_cure) << "cell " << j;
    EXPECT_NEAR(state.dose[j], ip * t, 1e-12 * ip * t);
  }
}

TEST(CuringPlant, StationarySourceWithoutBleachingMatchesClosedForm) {
  config::Scenario s = SmallScenario();
  s.material.bleaching = false;
  const CuringPlant plant(s);
  const double power = 300.0, dt = 0.01;
  const int steps = 300;
  const PlantState state = Expose(plant, {power, 0.0}, dt, steps);
  for (int j : {2, 19, 20, 21, 39}) {
    const double ip = PhotonFlux(plant, s, power, j);
    const double expected_cure = 1.0 - std::exp(plant.kappa() * std::sqrt(ip) * steps * dt);
    EXPECT_NEAR(1.0 - state.monomer[j], expected_cure, 1e-9 * expected_cure) << "cell " << j;
  }
}

// A cosine mode cos(m pi x / L) with insulated ends is an eigenvector of the FTCS operator:
// per step it is multiplied by g = 1 - dt / rho_c (lambda 4 / dx^2 sin^2(m pi / (2 N)) + h).
TEST(CuringPlant, CosineHeatModeDecaysAtTheDiscreteFtcsRate) {
  config::Scenario s = SmallScenario();
  s.material.conductivity = 1.0e5;  // fast (but FTCS-stable) conduction: the mode decays visibly
  const CuringPlant plant(s);
  const int n = s.target.cells, mode = 3;
  const double dx = plant.cell_width(), dt = 0.01;
  const double rho_c = s.material.heat_capacity, lambda = s.material.conductivity,
               h = s.material.heat_loss, t_inf = s.material.ambient_temperature;
  const double k = mode * std::numbers::pi / s.target.length;

  PlantState state = plant.Initial();
  const Eigen::VectorXd shape = (k * plant.cell_centres().array()).cos();
  state.temperature = (t_inf + 2.0 * shape.array()).matrix();
  const int steps = 100;
  for (int i = 0; i < steps; ++i) state = plant.Step(state, {0.0, 0.0}, dt);

  const double eigen_rate =
      lambda * 4.0 / (dx * dx) * std::pow(std::sin(mode * std::numbers::pi / (2.0 * n)), 2) + h;
  const double discrete = 2.0 * std::pow(1.0 - dt * eigen_rate / rho_c, steps);
  const Eigen::VectorXd excess = (state.temperature.array() - t_inf).matrix();
  for (int j = 0; j < n; ++j) {
    EXPECT_NEAR(excess[j], discrete * shape[j], 1e-12) << "cell " << j;
  }
  // And close to the continuous decay exp(-(lambda k^2 + h) t / rho_c): the discretisation errors
  // are (k dx)^2 / 12 = 0.5 % of the spatial rate and n (r dt)^2 / 2 = 0.4 % from forward Euler.
  const double continuous = 2.0 * std::exp(-(lambda * k * k + h) * steps * dt / rho_c);
  EXPECT_NEAR(discrete, continuous, 0.02 * continuous);
  EXPECT_LT(discrete, 2.0 * 0.8);  // the test is not vacuous: the mode decayed by > 20 %
}

TEST(CuringPlant, EnergyBalanceClosesForAMovingSource) {
  config::Scenario s;
  s.target.absorption = {{0.0, 0.6, 0.7, 1.4}, {1.0, 0.6, 1.4, 1.0}};
  const CuringPlant plant(s);
  PlantState state = plant.Initial();
  for (int i = 0; i < 600; ++i) state = plant.Step(state, {250.0, 0.15}, 0.01);
  const double dx = plant.cell_width();
  const double stored = s.material.heat_capacity *
                        (state.temperature.array() - s.material.ambient_temperature).sum() * dx;
  const double released =
      s.material.enthalpy * s.material.monomer_initial * (1.0 - state.monomer.array()).sum() * dx;
  ASSERT_GT(released, 0.0);
  ASSERT_GT(state.heat_lost_j_per_m2, 0.01 * released);  // losses matter in this balance
  EXPECT_NEAR(stored + state.heat_lost_j_per_m2, released, 1e-6 * released);
  EXPECT_NEAR(state.energy_j, 250.0 * 6.0, 1e-9);
  EXPECT_NEAR(state.source_position_m, 0.2 + 0.15 * 6.0, 1e-12);
}

TEST(CuringPlant, ProfileInterpolatesLinearlyAndHoldsBeyondEnds) {
  const config::Profile p{{0.2, 0.4}, {1.0, 2.0}};
  Eigen::VectorXd x(4);
  x << 0.0, 0.25, 0.4, 1.0;
  const Eigen::VectorXd v = EvaluateProfile(p, x);
  EXPECT_DOUBLE_EQ(v[0], 1.0);
  EXPECT_NEAR(v[1], 1.25, 1e-15);
  EXPECT_DOUBLE_EQ(v[2], 2.0);
  EXPECT_DOUBLE_EQ(v[3], 2.0);
}

}  // namespace
}  // namespace curesim::plant
