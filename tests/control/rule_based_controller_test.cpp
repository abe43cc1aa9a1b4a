// The rule-based controller: its pass exposure against quadrature of the Lambertian kernel, the
// coordination of power and speed, the dwell at x_end (the whole loop: tests/runner).
#include "curesim/control/rule_based_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "curesim/plant/physics.hpp"

namespace curesim::control {
namespace {

config::Scenario Rules(double setpoint) {
  config::Scenario s;
  s.controller.type = config::ControllerType::kRuleBased;
  s.setpoint.cure = setpoint;
  config::ModelFromTruth(s);
  return s;
}

signals::Estimate Fresh(Eigen::Index n) {
  return {Eigen::VectorXd::Ones(n),
          Eigen::VectorXd::Ones(n),
          Eigen::VectorXd::Zero(n),
          Eigen::VectorXd::Zero(n),
          0.0,
          0.0};
}

TEST(RuleBased, PassExposureIsTheKernelsIntegral) {
  const config::Scenario s = Rules(0.6);
  const RuleBasedController rules(s);
  // A cell passed at v receives integral sqrt(I(xi) / E_ph) dxi / v, sqrt(I) ~ d0 / xi^2 far out:
  // trapezoids over +-200 d0 leave out the tails, 2 / (200 pi) = 0.32 % of the whole.
  const double e_ph = plant::PhotonEnergyPerMole(s.source.wavelength);
  const double d0 = s.source.distance;
  const int n = 400000;
  const double span = 200.0 * d0, h = 2.0 * span / n;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double xi = -span + i * h;
    const double irradiance = 250.0 * d0 * d0 / (std::numbers::pi * std::pow(xi * xi + d0 * d0, 2));
    sum += (i == 0 || i == n ? 0.5 : 1.0) * std::sqrt(irradiance / e_ph) * h;
  }
  const double expected = sum / 0.1;
  const double tails = 2.0 / (200.0 * std::numbers::pi);
  EXPECT_NEAR(rules.PassExposure(250.0, 0.1) * (1.0 - tails), expected, 1e-5 * expected);
}

TEST(RuleBased, SlowsAtFullPowerOrRunsFastAtLowPowerToDeliverThePass) {
  for (const double setpoint : {0.3, 0.9}) {
    SCOPED_TRACE(setpoint);
    const config::Scenario s = Rules(setpoint);
    const RuleBasedController rules(s);
    const Eigen::Index n = s.target.cells;
    // Mid-scan: the cells behind the source at the set point, those ahead fresh, the lamp on.
    const double p = 0.6;
    const Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(n, 0.005, s.target.length - 0.005);
    signals::Estimate estimate = Fresh(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      if (x[k] < p) estimate.monomer[k] = 1.0 - setpoint;
    }
    const signals::ControlContext context{3.0, p, {s.source.power_max, 0.1}};
    const auto step = rules.Compute(rules.Initial(), estimate, context);
    // The pass wanted: max N_k / F(x_k - p) over the window, at the doses the step used.
    const config::RuleBasedConfig& c = s.controller.rule_based;
    double wanted = 0.0;
    for (Eigen::Index k = 0; k < n; ++k) {
      if (x[k] < p - c.lookbehind - 1e-12 || x[k] > p + c.lookahead) continue;
      const double share =
          (0.5 * std::numbers::pi + std::atan((x[k] - p) / s.source.distance)) / std::numbers::pi;
      wanted = std::max(wanted, rules.Need(estimate, step.state.dose, k) / share);
    }
    ASSERT_GT(wanted, 0.0);
    if (setpoint < 0.5) {  // less than a full pass: full speed, the power turned down
      EXPECT_DOUBLE_EQ(step.input.velocity_mps, s.actuator.velocity_max);
      EXPECT_LT(step.input.power_w, 0.5 * s.source.power_max);
    } else {  // more: full power, slowed down
      EXPECT_DOUBLE_EQ(step.input.power_w, s.source.power_max);
      EXPECT_LT(step.input.velocity_mps, 0.5 * s.actuator.velocity_max);
    }
    EXPECT_NEAR(rules.PassExposure(step.input.power_w, step.input.velocity_mps), wanted,
                1e-12 * wanted);
  }
}

TEST(RuleBased, DwellsAtTheEndThenRampsTheLampDown) {
  const config::Scenario s = Rules(0.6);
  const RuleBasedController rules(s);
  const Eigen::Index n = s.target.cells;
  signals::Estimate estimate = Fresh(n);
  const double x_end = s.actuator.x_end;
  const signals::ControlContext at_end{6.0, x_end, {s.source.power_max, 0.0}};
  auto step = rules.Compute(rules.Initial(), estimate, at_end);
  EXPECT_EQ(step.input.velocity_mps, 0.0);
  EXPECT_EQ(step.input.power_w, s.source.power_max);    // the cell under it is uncured
  estimate.monomer.setConstant(1.0 - s.setpoint.cure);  // every cell at the set point
  step = rules.Compute(rules.Initial(), estimate, at_end);
  EXPECT_EQ(step.input.velocity_mps, 0.0);
  EXPECT_DOUBLE_EQ(step.input.power_w,
                   s.source.power_max * (1.0 - s.actuator.power_slew_max));  // ramping down
}

TEST(RuleBased, InvalidEstimateHoldsThePreviousInput) {
  const config::Scenario s = Rules(0.6);
  const RuleBasedController rules(s);
  signals::Estimate estimate = Fresh(s.target.cells);
  estimate.monomer[10] = std::nan("");
  const signals::ControlContext context{1.0, 0.4, {120.0, 0.15}};
  const auto step = rules.Compute(rules.Initial(), estimate, context);
  EXPECT_EQ(step.report.status, signals::SolveReport::kInvalidEstimate);
  EXPECT_EQ(step.input.power_w, 120.0);
  EXPECT_EQ(step.input.velocity_mps, 0.15);
}

}  // namespace
}  // namespace curesim::control
