// The whole-scan plan: its fit on the true kernel, and its walk within the actuator's limits.
#include "curesim/control/scan_plan.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "curesim/control/triangular_source.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "curesim/plant/small_argument_exp.hpp"

namespace curesim::control {
namespace {

constexpr double kDistance = 0.05;
constexpr double kKappa = -0.186 * 22.583179581272429;  // -0.186 sqrt(0.6 * 10 * 85)

struct PlanFixture {
  Eigen::VectorXd x = plant::CellCentres(1.4, 140);
  double u_max = AmplitudeFromPower(300.0, kDistance, plant::PhotonEnergyPerMole(365e-9));
  ScanPlanSettings settings;
  PlanFixture(double bleach_rate = 0.0) {
    settings.amplitude_max = u_max;
    settings.bleach_rate = bleach_rate;
  }
};

// Effective exposure need for a uniform cure set point from fresh monomer.
double Need(double setpoint) { return std::log(1.0 - setpoint) / kKappa; }

TEST(ScanPlan, BleachingCarriedAsAProductStaysWithinRoundOffOfItsExp) {
  // The fit's longest chain: a factor per variable (52 at x_start), each exponent at the bound.
  double product = 1.0;
  double exponent = 0.0;
  for (int i = 0; i < 60; ++i) {
    const double step = kSmallBleachExponent * (0.5 + 0.5 * std::sin(i));
    product *= plant::ExpOfSmall(-step);
    exponent += step;
    EXPECT_NEAR(product, std::exp(-exponent), 1e-14 * std::exp(-exponent)) << i;
  }
}

TEST(ScanPlan, FixtureSettingsAreValid) {
  const PlanFixture s;
  std::string error;
  EXPECT_TRUE(s.settings.IsValid(&error)) << error;
  EXPECT_TRUE(s.settings.IsValid(nullptr));
}

TEST(ScanPlan, InvalidSettingsNameTheFieldAndTheBound) {
  const auto error_of = [](void (*spoil)(ScanPlanSettings&)) {
    PlanFixture s;
    spoil(s.settings);
    std::string error;
    EXPECT_FALSE(s.settings.IsValid(&error));
    return error;
  };
  EXPECT_EQ(error_of([](ScanPlanSettings& p) { p.x_end_m = 0.1; }),
            "x_end_m = 0.1 must be > x_start_m = 0.2");
  EXPECT_EQ(error_of([](ScanPlanSettings& p) { p.distance_m = 0.0; }),
            "distance_m = 0 must be > 0");
  EXPECT_EQ(error_of([](ScanPlanSettings& p) { p.node_spacing_m = -0.01; }),
            "node_spacing_m = -0.01 must be > 0");
  EXPECT_EQ(error_of([](ScanPlanSettings& p) { p.amplitude_max = 0.0; }),
            "amplitude_max = 0 must be > 0");
  EXPECT_EQ(error_of([](ScanPlanSettings& p) { p.velocity_max = std::nan(""); }),
            "velocity_max = nan must be > 0");
  EXPECT_EQ(error_of([](ScanPlanSettings& p) { p.control_period_s = 0.0; }),
            "control_period_s = 0 must be > 0");
  EXPECT_EQ(error_of([](ScanPlanSettings& p) { p.power_slew = -0.2; }),
            "power_slew = -0.2 must be > 0");
  EXPECT_EQ(error_of([](ScanPlanSettings& p) { p.bleach_rate = -1.0; }),
            "bleach_rate = -1 must be >= 0");
  EXPECT_EQ(error_of([](ScanPlanSettings& p) { p.smoothing = -1e-3; }),
            "smoothing = -0.001 must be >= 0");
}

TEST(ScanPlan, PlannerRejectsInvalidSettingsWithTheirMessage) {
  PlanFixture s;
  s.settings.node_spacing_m = 0.0;
  try {
    const ScanPlanner planner(s.x, s.settings);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ScanPlanner: node_spacing_m = 0 must be > 0");
  }
}

TEST(ScanPlan, CellsBeyondTheReachBehindAreLeftOutWithLittleEffect) {
  // A varying need and some bleaching, mid-scan: the fit without the cells more than 4 d0 behind
  // p against the fit over all of them, to 1 % of the largest delivery and end dwell.
  PlanFixture all(2.0);
  PlanFixture reach(2.0);
  reach.settings.fit_reach_behind_m = 4.0 * kDistance;
  const ScanPlanner full(all.x, all.settings);
  const ScanPlanner cut(reach.x, reach.settings);
  Eigen::VectorXd need(140);
  Eigen::VectorXd dose(140);
  const double p = 0.713;
  for (Eigen::Index j = 0; j < 140; ++j) {
    // Behind p the cells have had their dose: a residual of +-5 % of the need is left.
    const double wave = std::sin(9.0 * all.x(j));
    need(j) = all.x(j) < p - kDistance ? 0.05 * Need(0.5) * wave : Need(0.5) * (1.0 + 0.2 * wave);
    dose(j) = 0.002 * std::max(0.0, 0.6 - all.x(j));
  }
  const Eigen::VectorXd eta = Eigen::VectorXd::Ones(140);
  const ScanPlan warm = full.Fit(0.2, need, eta, dose, Eigen::VectorXd(), 0.0);
  const ScanPlan a = full.Fit(p, need, eta, dose, warm.packed, 0.3);
  const ScanPlan b = cut.Fit(p, need, eta, dose, warm.packed, 0.3);
  ASSERT_TRUE(b.converged);
  ASSERT_EQ(a.density.size(), b.density.size());
  const double scale = std::max(a.density.maxCoeff(), a.end_dwell);
  // The densities, less well determined than the delivery (the kernel is 2.5 segments wide).
  EXPECT_LE((a.density - b.density).cwiseAbs().maxCoeff(), 0.03 * scale);
  EXPECT_NEAR(a.end_dwell, b.end_dwell, 0.01 * scale);
  for (Eigen::Index j = 0; j < 140; ++j) {
    if (all.x(j) >= 0.2 && all.x(j) < p - 4.0 * kDistance) {
      EXPECT_EQ(b.delivered(j), 0.0) << "left out: " << j;
    } else if (all.x(j) >= p && all.x(j) <= 1.2) {
      EXPECT_NEAR(b.delivered(j), a.delivered(j), 0.01 * a.delivered.maxCoeff()) << j;
    }
  }
}

TEST(ScanPlan, FitsAUniformNeedOnTheTrueKernel) {
  const PlanFixture s;
  const ScanPlanner planner(s.x, s.settings);
  const Eigen::VectorXd need = Eigen::VectorXd::Constant(140, Need(0.5));
  const ScanPlan plan = planner.Fit(0.2, need, Eigen::VectorXd::Ones(140),
                                    Eigen::VectorXd::Zero(140), Eigen::VectorXd(), 0.0);
  ASSERT_TRUE(plan.converged);
  EXPECT_GT(plan.start_dwell, 0.0) << "the first cells need a dwell";
  EXPECT_GT(plan.end_dwell, 0.0);
  double worst = 0.0;
  for (Eigen::Index j = 0; j < 140; ++j) {
    if (s.x(j) < 0.2 || s.x(j) > 1.2) {
      EXPECT_EQ(plan.delivered(j), 0.0);  // not fitted
      continue;
    }
    // In cure terms: alpha = 1 - exp(kappa P).
    const double cure = 1.0 - std::exp(kKappa * plan.delivered(j));
    worst = std::max(worst, std::abs(cure - 0.5));
  }
  EXPECT_LE(worst, 0.01);
  // Interior density: need / integral of K over the path, the kernel's heavy tails beyond the
  // path being missing (6.8 % at mid-panel; an infinite path would give need / (pi d0)).
  const Eigen::Index middle = plan.density.size() / 2;
  const double x = 0.5 * (plan.breaks(middle) + plan.breaks(middle + 1));
  const double path =
      kDistance * (std::atan((1.2 - x) / kDistance) - std::atan((0.2 - x) / kDistance));
  EXPECT_NEAR(plan.density(middle), Need(0.5) / path, 0.02 * plan.density(middle));
  EXPECT_GT(plan.density(middle), 1.05 * Need(0.5) / (M_PI * kDistance));
}

TEST(ScanPlan, WalkDwellsThenScansWithinTheActuatorLimits) {
  const PlanFixture s(3.0);
  const ScanPlanner planner(s.x, s.settings);
  const Eigen::VectorXd need = Eigen::VectorXd::Constant(140, Need(0.8));
  const ScanPlan plan = planner.Fit(0.2, need, Eigen::VectorXd::Ones(140),
                                    Eigen::VectorXd::Zero(140), Eigen::VectorXd(), 0.0);
  const PlannedInputs walk = planner.Walk(plan, 0.0, 400);
  const double dt = s.settings.control_period_s, slew = s.settings.power_slew;
  double previous_u = 0.0, previous_x = 0.2;
  bool moved = false, finished = false;
  for (Eigen::Index i = 0; i < walk.amplitude.size(); ++i) {
    const double u = walk.amplitude(i), x = walk.position(i);
    // Power slew on phi ~ u^2, amplitude in [0, u_max], velocity in [0, v_max], never past x_end.
    EXPECT_LE(std::abs(u * u - previous_u * previous_u), slew * s.u_max * s.u_max * (1 + 1e-12));
    EXPECT_GE(u, 0.0);
    EXPECT_LE(u, s.u_max);
    EXPECT_GE(x - previous_x, -1e-15);
    EXPECT_LE(x - previous_x, s.settings.velocity_max * dt * (1 + 1e-12));
    EXPECT_LE(x, 1.2);
    if (!moved && x > 0.2) {
      moved = true;
      EXPECT_EQ(walk.start_dwell_left(i), 0.0) << "moves only once the start dwell is delivered";
    }
    if (x == 1.2 && u == 0.0) {
      finished = true;
      break;
    }
    previous_u = u;
    previous_x = x;
  }
  EXPECT_TRUE(moved);
  EXPECT_TRUE(finished) << "the end ramp reaches power 0 at x_end";
}

TEST(ScanPlan, RampDownExposureSumsTheSlewLimitedSteps) {
  const PlanFixture s;
  const ScanPlanner planner(s.x, s.settings);
  const double dt = s.settings.control_period_s;
  // From full power: phi = 240, 180, 120, 60, 0 W.
  double expected = 0.0;
  for (const double f : {0.8, 0.6, 0.4, 0.2}) expected += std::sqrt(f) * s.u_max * dt;
  EXPECT_NEAR(planner.RampDownExposure(s.u_max), expected, 1e-12);
  EXPECT_EQ(planner.RampDownExposure(0.0), 0.0);
  EXPECT_NEAR(planner.SlewUp(0.0), std::sqrt(0.2) * s.u_max, 1e-15);
  EXPECT_EQ(planner.SlewDown(std::sqrt(0.2) * s.u_max), 0.0);
}

}  // namespace
}  // namespace curesim::control
