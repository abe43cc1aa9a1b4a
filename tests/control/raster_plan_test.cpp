// The MPC on a panel: the per-cell triangle across the pass, the raster's whole-scan plan (its
// exposure against quadrature of the true kernel, its fit of a uniform panel, one pass equal to the
// strip's plan) and the closed loop on a small panel.
#include "curesim/control/raster_plan.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "curesim/config/scenario.hpp"
#include "curesim/control/mpc_controller.hpp"
#include "curesim/control/scan_plan.hpp"
#include "curesim/control/triangular_source.hpp"
#include "curesim/plant/actuator_limits.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "curesim/plant/grid.hpp"
#include "support/panel_scenario.hpp"

namespace curesim::control {
namespace {

constexpr double kDistance = 0.05;
constexpr double kKappa = -0.186 * 22.583179581272429;  // -0.186 sqrt(0.6 * 10 * 85)
constexpr double kPi = std::numbers::pi;

double Kernel(double dx, double dy) {
  return kDistance * kDistance / (dx * dx + dy * dy + kDistance * kDistance);
}

// Composite Simpson on [a, b] with n (even) intervals.
template <class F>
double Simpson(F f, double a, double b, int n = 2000) {
  const double h = (b - a) / n;
  double sum = f(a) + f(b);
  for (int i = 1; i < n; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * f(a + i * h);
  return sum * h / 3.0;
}

double UMax() { return AmplitudeFromPower(300.0, kDistance, plant::PhotonEnergyPerMole(365e-9)); }

ScanPlanSettings Settings(double bleach_rate) {
  ScanPlanSettings s;
  s.amplitude_max = UMax();
  s.bleach_rate = bleach_rate;
  return s;
}

// ---------------------------------------------------------------------------------------------
// The triangle across the pass.

TEST(TriangularSourcePanel, PeakAndIntegralEqualTheKernelsOffThePass) {
  // A cell 4 cm off the pass: the triangle's peak and x-integral are the Lorentzian's in x,
  // (d0 / c)^2 and pi d0^2 / c, to round-off.
  const double dy = 0.04;
  const double c = std::sqrt(dy * dy + kDistance * kDistance);
  const TriangularSource source = TriangularSource::AcrossThePass(
      Eigen::VectorXd::Constant(1, 0.7), Eigen::VectorXd::Constant(1, dy), kDistance,
      AreaMatchedHalfWidth(kDistance), 0.0);
  const Eigen::VectorXd gain = Eigen::VectorXd::Ones(1);
  const auto u = [&](double x_a) { return source.Evaluate(gain, SourceInput(1.0, x_a))(0); };
  EXPECT_NEAR(u(0.7), Kernel(0.0, dy), 1e-15);
  EXPECT_NEAR(source.half_widths()(0), kPi * c, 1e-15);
  // The triangle's integral over x_a, exact on its kinks (the integrand is piecewise linear).
  const double w = source.half_widths()(0);
  const double integral = Simpson(u, 0.7 - w, 0.7, 2) + Simpson(u, 0.7, 0.7 + w, 2);
  EXPECT_NEAR(integral, kPi * kDistance * kDistance / c, 1e-14);
  // ... and the true kernel's: quadrature over +-100 m (in s = tan t) plus the tails beyond,
  // 2 (d0^2 / c) (pi / 2 - atan(100 / c)).
  const double kernel_integral =
      Simpson([&](double t) { return Kernel(std::tan(t), dy) / std::pow(std::cos(t), 2); },
              -std::atan(100.0), std::atan(100.0), 20000) +
      2.0 * kDistance * kDistance / c * (0.5 * kPi - std::atan(100.0 / c));
  EXPECT_NEAR(integral, kernel_integral, 1e-9 * integral);
}

TEST(TriangularSourcePanel, JacobianEqualsCentralDifferences) {
  // Cells on several rows around the pass, the source off every kink; relative 1e-7.
  const Eigen::Index n = 60;
  Eigen::VectorXd x(n);
  Eigen::VectorXd dy(n);
  Eigen::VectorXd gain(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    x(j) = 0.2 + 0.0137 * static_cast<double>(j % 30);
    dy(j) = (j < 30 ? 0.03 : -0.07) + 0.001 * static_cast<double>(j % 7);
    gain(j) = 0.8 + 0.01 * static_cast<double>(j % 5);
  }
  const TriangularSource source =
      TriangularSource::AcrossThePass(x, dy, kDistance, AreaMatchedHalfWidth(kDistance), 0.05);
  int compared = 0;
  for (const double x_a : {0.3113, 0.4471, 0.5029}) {
    const SourceInput at(0.21, x_a);
    const Eigen::MatrixXd jacobian = source.Jacobian(gain, at);
    for (Eigen::Index col = 0; col < 2; ++col) {
      const double h = 1e-6;
      SourceInput plus = at;
      SourceInput minus = at;
      plus(col) += h;
      minus(col) -= h;
      const Eigen::VectorXd diff =
          (source.Evaluate(gain, plus) - source.Evaluate(gain, minus)) / (2.0 * h);
      const double scale = std::max(diff.cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_LE((jacobian.col(col) - diff).cwiseAbs().maxCoeff(), 1e-7 * scale)
          << "x_a " << x_a << " column " << col;
      compared += static_cast<int>((diff.array() != 0.0).count());
    }
  }
  EXPECT_GT(compared, 100);
  // The cut-off: a cell whose peak factor is below it has no exposure and no footprint.
  const TriangularSource cut = TriangularSource::AcrossThePass(
      Eigen::VectorXd::Constant(1, 0.5), Eigen::VectorXd::Constant(1, 0.2), kDistance,
      AreaMatchedHalfWidth(kDistance), 0.2);
  EXPECT_TRUE(cut.Footprint(0.5).empty());
  EXPECT_EQ(cut.Shape(0.5)(0), 0.0);
}

TEST(TriangularSourcePanel, OnThePassRowItIsTheStripTriangleBitForBit) {
  const Eigen::VectorXd x = plant::CellCentres(1.4, 140);
  const double w = AreaMatchedHalfWidth(kDistance);
  const TriangularSource strip(x, w);
  const TriangularSource row =
      TriangularSource::AcrossThePass(x, Eigen::VectorXd::Zero(140), kDistance, w, 0.2);
  Eigen::VectorXd gain(140);
  for (Eigen::Index j = 0; j < 140; ++j) gain(j) = 0.5 + 0.007 * static_cast<double>(j);
  for (const double x_a : {0.2, 0.4567, 0.705, 1.2}) {
    const SourceInput at(0.3, x_a);
    EXPECT_TRUE((strip.Shape(x_a).array() == row.Shape(x_a).array()).all());
    EXPECT_TRUE((strip.Evaluate(gain, at).array() == row.Evaluate(gain, at).array()).all());
    EXPECT_TRUE((strip.Jacobian(gain, at).array() == row.Jacobian(gain, at).array()).all());
    EXPECT_EQ(strip.Footprint(x_a), row.Footprint(x_a));
  }
}

// ---------------------------------------------------------------------------------------------
// The raster plan.

struct Panel {
  Eigen::VectorXd x = plant::CellCentres(1.4, 140);
  Eigen::VectorXd y = plant::CellCentres(0.6, 60);
  std::vector<double> passes{0.1, 0.2, 0.3, 0.4, 0.5};
};

RasterPlanSettings PanelSettings(const Panel& p, double bleach_rate, int stride) {
  RasterPlanSettings r;
  r.scan = Settings(bleach_rate);
  r.pass_y = p.passes;
  r.column_stride = stride;
  r.row_stride = stride;
  return r;
}

TEST(RasterPlan, DeliveredExposureEqualsQuadratureOfTheKernel) {
  // A plan fitted from the middle of pass 1 (the first pass back) on a patchy need, no bleaching:
  // P_j on the fitted cells against Simpson quadrature of K along every remaining pass's density
  // plus its dwells; relative 1e-8 of the largest P.
  const Panel p;
  const RasterScanPlanner planner(p.x, p.y, PanelSettings(p, 0.0, 3));
  const Eigen::Index n = 140 * 60;
  Eigen::VectorXd need(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double x = p.x(j % 140);
    const double y = p.y(j / 140);
    need(j) = 0.2 + 0.1 * std::sin(7.0 * x) * std::cos(5.0 * y) + (x > 0.6 && y > 0.3 ? 0.08 : 0.0);
  }
  Eigen::VectorXd eta = Eigen::VectorXd::Ones(n);
  for (Eigen::Index j = 0; j < n; ++j) eta(j) = 0.8 + 0.4 * p.x(j % 140) * p.y(j / 140);
  const int pass = 1;
  const double xi = 0.537;
  const RasterPlan plan =
      planner.Fit(pass, xi, need, eta, Eigen::VectorXd::Zero(n), Eigen::VectorXd(), 0.0);
  ASSERT_TRUE(plan.converged);
  const int segments = planner.num_grid_segments();
  const int stride = segments + 2;
  const double spacing = 1.0 / segments;
  double largest = plan.fit_delivered.maxCoeff();
  double worst = 0.0;
  const std::vector<Eigen::Index>& cells = planner.fit_cells();
  for (std::size_t r = 0; r < cells.size(); r += 7) {
    const Eigen::Index j = cells[r];
    const double x = p.x(j % 140);
    const double y = p.y(j / 140);
    double total = 0.0;
    for (int q = pass; q < 5; ++q) {
      const double local = planner.Local(q, x);
      const double dy = y - p.passes[static_cast<std::size_t>(q)];
      const double* v = plan.packed.data() + q * stride;
      total += v[0] * Kernel(local - 0.2, dy) + v[segments + 1] * Kernel(local - 1.2, dy);
      for (int s = 0; s < segments; ++s) {
        const double b0 = std::max(0.2 + s * spacing, q == pass ? xi : 0.2);
        const double b1 = 0.2 + (s + 1) * spacing;
        if (b1 <= b0) continue;
        total += v[1 + s] * Simpson([&](double at) { return Kernel(local - at, dy); }, b0, b1, 200);
      }
    }
    total *= std::sqrt(eta(j));
    worst = std::max(worst, std::abs(total - plan.fit_delivered(static_cast<Eigen::Index>(r))));
  }
  EXPECT_LE(worst, 1e-8 * largest);
  // Behind the source on the current pass and on the past pass the plan is empty.
  EXPECT_EQ(plan.packed.segment(0, stride).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(plan.packed(stride), 0.0) << "no start dwell mid-pass";
}

TEST(RasterPlan, SquareIntegralEqualsQuadrature) {
  for (const double dy : {0.0, 0.03, 0.11}) {
    const double c = std::sqrt(dy * dy + kDistance * kDistance);
    for (const double s : {-0.4, 0.013, 0.25}) {
      const double quadrature =
          Simpson([&](double t) { return std::pow(Kernel(t, dy), 2); }, 0.0, s, 4000);
      EXPECT_NEAR(RasterScanPlanner::SquareIntegral(s, c, kDistance), quadrature,
                  1e-12 * std::abs(quadrature) + 1e-16);
    }
  }
}

TEST(RasterPlan, UniformPanelPlanMeetsTheNeedOnTheInterior) {
  // Fresh monomer, set point 0.6, no bleaching: the plan's delivery in cure terms over the
  // interior (x 0.3-1.1, y 0.2-0.4) has mean 0.6 within 0.002 and no cell off by more than 0.015
  // (the ripple across the passes, 10 cm apart at d0 = 5 cm, which no density along x can remove).
  const Panel p;
  const RasterScanPlanner planner(p.x, p.y, PanelSettings(p, 0.0, 2));
  const Eigen::Index n = 140 * 60;
  const double need = std::log(0.4) / kKappa;
  const RasterPlan plan =
      planner.Fit(0, 0.2, Eigen::VectorXd::Constant(n, need), Eigen::VectorXd::Ones(n),
                  Eigen::VectorXd::Zero(n), Eigen::VectorXd(), 0.0);
  ASSERT_TRUE(plan.converged);
  double sum = 0.0;
  double worst = 0.0;
  int count = 0;
  const std::vector<Eigen::Index>& cells = planner.fit_cells();
  for (std::size_t r = 0; r < cells.size(); ++r) {
    const double x = p.x(cells[r] % 140);
    const double y = p.y(cells[r] / 140);
    if (x < 0.3 || x > 1.1 || y < 0.2 || y > 0.4) continue;
    const double cure = 1.0 - std::exp(kKappa * plan.fit_delivered(static_cast<Eigen::Index>(r)));
    sum += cure;
    worst = std::max(worst, std::abs(cure - 0.6));
    ++count;
  }
  ASSERT_GT(count, 100);
  EXPECT_NEAR(sum / count, 0.6, 0.002);
  EXPECT_LE(worst, 0.015);
  // Every pass starts with a dwell (at rest, the power ramping up) and has densities.
  const int stride = planner.num_grid_segments() + 2;
  for (int q = 0; q < 5; ++q) {
    EXPECT_GT(plan.packed(q * stride), 0.0) << "pass " << q;
    EXPECT_GT(plan.packed(q * stride + stride / 2), 0.0) << "pass " << q;
  }
}

TEST(RasterPlan, OnePassIsTheStripPlan) {
  // One pass on a strip's row, every cell fitted, bleaching on: the strip planner's plan to
  // relative 1e-9, from x_start (cold: the raster iterates the bleaching fixed point four times,
  // the strip once per call) and from mid-scan (warm).
  const Eigen::VectorXd x = plant::CellCentres(1.4, 140);
  const double bleach = 3.0;
  RasterPlanSettings r;
  r.scan = Settings(bleach);
  r.pass_y = {0.005};
  const RasterScanPlanner raster(x, Eigen::VectorXd::Constant(1, 0.005), r);
  const ScanPlanner strip(x, r.scan);
  Eigen::VectorXd need(140);
  Eigen::VectorXd eta(140);
  Eigen::VectorXd dose(140);
  for (Eigen::Index j = 0; j < 140; ++j) {
    need(j) = 0.18 + 0.05 * std::sin(9.0 * x(j));
    eta(j) = x(j) > 0.5 && x(j) < 0.7 ? 0.6 : 1.0;
    dose(j) = 0.002 * std::max(0.0, 0.6 - x(j));
  }
  const auto compare = [](const ScanPlan& a, const ScanPlan& b) {
    ASSERT_EQ(a.density.size(), b.density.size());
    const double scale = std::max(
        {a.density.size() > 0 ? a.density.cwiseAbs().maxCoeff() : 0.0, a.end_dwell, 1e-300});
    if (a.density.size() > 0) {
      EXPECT_LE((a.density - b.density).cwiseAbs().maxCoeff(), 1e-9 * scale);
    }
    EXPECT_NEAR(a.start_dwell, b.start_dwell, 1e-9 * scale);
    EXPECT_NEAR(a.end_dwell, b.end_dwell, 1e-9 * scale);
    EXPECT_LE((a.breaks - b.breaks).cwiseAbs().maxCoeff(), 1e-15);
  };
  ScanPlan from_start = strip.Fit(0.2, need, eta, dose, Eigen::VectorXd(), 0.0);
  for (int pass = 0; pass < 3; ++pass) {
    from_start = strip.Fit(0.2, need, eta, dose, from_start.packed, 0.0);
  }
  const RasterPlan raster_start = raster.Fit(0, 0.2, need, eta, dose, Eigen::VectorXd(), 0.0);
  compare(from_start, raster_start.current);
  const ScanPlan mid = strip.Fit(0.613, need, eta, dose, from_start.packed, 0.3);
  const RasterPlan raster_mid = raster.Fit(0, 0.613, need, eta, dose, raster_start.packed, 0.3);
  compare(mid, raster_mid.current);
  const ScanPlan end = strip.Fit(1.2, need, eta, dose, mid.packed, 0.2);
  const RasterPlan raster_end = raster.Fit(0, 1.2, need, eta, dose, raster_mid.packed, 0.2);
  compare(end, raster_end.current);
  // The fitted cells' delivery too.
  const std::vector<Eigen::Index>& cells = raster.fit_cells();
  double worst = 0.0;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    worst = std::max(worst, std::abs(mid.delivered(cells[k]) -
                                     raster_mid.fit_delivered(static_cast<Eigen::Index>(k))));
  }
  EXPECT_LE(worst, 1e-9 * mid.delivered.maxCoeff());
  EXPECT_EQ(cells.size(), 100u);
}

// ---------------------------------------------------------------------------------------------
// The closed loop on a small panel.

config::Scenario SmallPanel() {
  config::Scenario s = testing::PanelScenario(testing::kThreePassPanel);
  s.setpoint.cure = 0.6;
  s.time.t_end = 30.0;
  s.controller.type = config::ControllerType::kMpc;
  return s;
}

TEST(MpcPanel, ClosedLoopOnASmallPanelCuresTheInterior) {
  // 0.4 x 0.3 m at 1 cm, three passes at y = 0.05, 0.15, 0.25 m over x 0.05-0.35 m, the truth as
  // the estimate. The run ends at the last pass's end with the lamp off; over the interior (5 cm in
  // from the scan's ends and from the outer passes: x 0.1-0.3, y 0.1-0.2 m) the final cure is
  // within 0.01 RMS and 0.02 of the set point (measured 0.0069, 0.0119); the controller's dose
  // equals the plant's to 1e-9.
  const config::Scenario s = SmallPanel();
  const MpcController controller(s);
  ASSERT_TRUE(controller.on_panel());
  const plant::CuringPlant plant(s);
  const plant::ActuatorLimits limits(s);
  const plant::RasterPath& path = plant.path();
  plant::PlantState state = plant.Initial();
  MpcState cs = controller.Initial();
  signals::ActuatorInput applied;
  bool finished = false;
  int fallbacks = 0;
  int passes_seen = 0;
  double dose_error = 0.0;
  const int steps = static_cast<int>(s.time.t_end / s.time.control_dt);
  for (int k = 0; k < steps && !finished; ++k) {
    const signals::Estimate estimate{state.monomer, plant.absorption(),
                                     Eigen::VectorXd::Zero(state.monomer.size()),
                                     Eigen::VectorXd::Zero(state.monomer.size())};
    const signals::ControlContext context{k * s.time.control_dt,
                                          state.source_position_m,
                                          applied,
                                          path.AtPassEnd(state.source_position_m, state.path),
                                          state.path.y_m,
                                          state.path.pass,
                                          state.path.turning};
    const MpcStep step = controller.Compute(cs, estimate, context);
    dose_error = std::max(dose_error, (step.state.dose - state.dose).cwiseAbs().maxCoeff());
    if (step.report.fallback) ++fallbacks;
    passes_seen = std::max(passes_seen, state.path.pass + 1);
    const signals::ActuatorInput command =
        limits.Saturate(step.input, applied, state.source_position_m, state.path);
    finished = limits.Finished(command, state.source_position_m, state.path);
    if (finished) break;
    for (int i = 0; i < 5; ++i) state = plant.Step(state, command, s.time.plant_dt);
    applied = command;
    cs = step.state;
  }
  ASSERT_TRUE(finished) << "the scan did not end within t_end";
  EXPECT_EQ(passes_seen, 3);
  EXPECT_EQ(fallbacks, 0);
  EXPECT_LE(dose_error, 1e-9 * state.dose.maxCoeff());
  const Eigen::VectorXd cure = plant.Cure(state);
  double sum2 = 0.0;
  double worst = 0.0;
  int count = 0;
  for (Eigen::Index iy = 0; iy < 30; ++iy) {
    for (Eigen::Index ix = 0; ix < 40; ++ix) {
      const double x = (ix + 0.5) * 0.01;
      const double y = (iy + 0.5) * 0.01;
      if (x < 0.1 || x > 0.3 || y < 0.1 || y > 0.2) continue;
      const double e = cure(iy * 40 + ix) - 0.6;
      sum2 += e * e;
      worst = std::max(worst, std::abs(e));
      ++count;
    }
  }
  ASSERT_EQ(count, 200);
  EXPECT_LE(std::sqrt(sum2 / count), 0.01);
  EXPECT_LE(worst, 0.02);
}

}  // namespace
}  // namespace curesim::control
