#include "curesim/control/triangular_source.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace curesim::control {
namespace {

constexpr double kDistance = 0.05;          // d0 [m]
constexpr double kPhotonEnergy = 327744.0;  // E_ph at 365 nm [J/mol]
constexpr double kPowerMax = 300.0;         // phi_max [W]

Eigen::VectorXd DefaultCells() {
  Eigen::VectorXd x(140);
  for (Eigen::Index j = 0; j < x.size(); ++j) x(j) = (static_cast<double>(j) + 0.5) * 0.01;
  return x;
}

TEST(TriangularSource, FullPowerAmplitudeMatchesTheModelDefaults) {
  const double u_max = AmplitudeFromPower(kPowerMax, kDistance, kPhotonEnergy);
  EXPECT_NEAR(u_max, 0.341, 5e-4);
  EXPECT_DOUBLE_EQ(u_max * u_max,
                   kPowerMax / (std::numbers::pi * kDistance * kDistance * kPhotonEnergy));
}

TEST(TriangularSource, PowerAndAmplitudeConvertBothWays) {
  for (const double power : {0.0, 1.0, 37.5, 150.0, 300.0}) {
    const double u = AmplitudeFromPower(power, kDistance, kPhotonEnergy);
    EXPECT_NEAR(PowerFromAmplitude(u, kDistance, kPhotonEnergy), power, 1e-12 * (1.0 + power));
  }
  // Half the amplitude is a quarter of the power (square-root law).
  const double u_max = AmplitudeFromPower(kPowerMax, kDistance, kPhotonEnergy);
  EXPECT_NEAR(PowerFromAmplitude(0.5 * u_max, kDistance, kPhotonEnergy), 75.0, 1e-10);
  EXPECT_EQ(AmplitudeFromPower(-5.0, kDistance, kPhotonEnergy), 0.0);
  EXPECT_EQ(PowerFromAmplitude(-0.1, kDistance, kPhotonEnergy), 0.0);
}

// w = pi d0 makes the triangle's area u_m w equal to the integral of sqrt(I_p) of the Lambertian
// source, sqrt(phi / (pi E_ph)) * integral of d0 / (x^2 + d0^2) dx = pi sqrt(phi / (pi E_ph)).
TEST(TriangularSource, AreaMatchedHalfWidthConservesTheIntegralOfTheRootIrradiance) {
  const double w = AreaMatchedHalfWidth(kDistance);
  EXPECT_DOUBLE_EQ(w, std::numbers::pi * kDistance);
  const double u_m = AmplitudeFromPower(kPowerMax, kDistance, kPhotonEnergy);
  // Midpoint rule on x = d0 tan(theta), which makes the integral of the 1/x^2 tails finite.
  const int n = 200000;
  double integral = 0.0;
  for (int i = 0; i < n; ++i) {
    const double theta = -0.5 * std::numbers::pi + (i + 0.5) * std::numbers::pi / n;
    const double x = kDistance * std::tan(theta);
    const double irradiance = kPowerMax * kDistance * kDistance /
                              (std::numbers::pi * std::pow(x * x + kDistance * kDistance, 2));
    const double dx_dtheta = kDistance / std::pow(std::cos(theta), 2);
    integral += std::sqrt(irradiance / kPhotonEnergy) * dx_dtheta * std::numbers::pi / n;
  }
  EXPECT_NEAR(u_m * w, integral, 1e-9 * integral);
  // And the peak: u_m = sqrt(I_p) at x = x_a.
  EXPECT_NEAR(u_m,
              std::sqrt(kPowerMax / (std::numbers::pi * kDistance * kDistance) / kPhotonEnergy),
              1e-15);
}

TEST(TriangularSource, ShapeIsATriangleOfTheGivenHalfWidth) {
  Eigen::VectorXd x(7);
  x << 0.0, 0.25, 0.5, 1.0, 1.5, 1.75, 2.0;
  const TriangularSource source(x, 1.0);
  Eigen::VectorXd expected(7);
  expected << 0.0, 0.25, 0.5, 1.0, 0.5, 0.25, 0.0;
  EXPECT_TRUE(source.Shape(1.0).isApprox(expected, 1e-15));
  EXPECT_EQ(source.Shape(5.0).norm(), 0.0);
}

TEST(TriangularSource, AmplitudeScalesWithRootOfAbsorptionAndWithBleaching) {
  const TriangularSource source(DefaultCells(), AreaMatchedHalfWidth(kDistance));
  const Eigen::VectorXd absorption = Eigen::VectorXd::Constant(140, 0.64);
  const Eigen::VectorXd bleaching = Eigen::VectorXd::Constant(140, 0.5);
  const Eigen::VectorXd gain = SourceGain(absorption, bleaching);
  EXPECT_NEAR(gain(3), 0.4, 1e-15);
  const SourceInput input(0.3, 0.705);  // exactly on cell 70
  const Eigen::VectorXd u = source.Evaluate(gain, input);
  EXPECT_NEAR(u(70), 0.4 * 0.3, 1e-15);
  EXPECT_NEAR(u(71), 0.4 * 0.3 * (1.0 - 0.01 / source.half_width()), 1e-15);
  EXPECT_THROW(SourceGain(absorption, Eigen::VectorXd::Ones(3)), std::invalid_argument);
}

TEST(TriangularSource, FootprintIsTheOpenSupportOfTheTriangle) {
  const TriangularSource source(DefaultCells(), AreaMatchedHalfWidth(kDistance));
  const auto footprint = source.Footprint(0.7);
  ASSERT_FALSE(footprint.empty());
  EXPECT_EQ(footprint.size(), 32u);  // 2 w / dx = 31.4 cells
  const Eigen::VectorXd shape = source.Shape(0.7);
  for (Eigen::Index j = 0; j < 140; ++j) {
    const bool inside = std::find(footprint.begin(), footprint.end(), j) != footprint.end();
    EXPECT_EQ(inside, shape(j) > 0.0) << "cell " << j;
  }
}

TEST(TriangularSource, JacobianUsesTheStatedConventionsAtTheKinks) {
  Eigen::VectorXd x(5);
  x << -0.5, 0.0, 0.25, 0.5, 0.75;
  const TriangularSource source(x, 0.5);
  const Eigen::VectorXd gain = Eigen::VectorXd::Ones(5);
  const Eigen::MatrixXd jacobian = source.Jacobian(gain, SourceInput(0.2, 0.0));
  // Cell at x_a: full shape, zero slope (mean of +-u_m/w).
  EXPECT_EQ(jacobian(1, kAmplitude), 1.0);
  EXPECT_EQ(jacobian(1, kPosition), 0.0);
  // Right flank: moving the source right raises u there.
  EXPECT_DOUBLE_EQ(jacobian(2, kAmplitude), 0.5);
  EXPECT_DOUBLE_EQ(jacobian(2, kPosition), 0.2 / 0.5);
  // |x_j - x_a| = w: outside.
  EXPECT_EQ(jacobian.row(0).norm(), 0.0);
  EXPECT_EQ(jacobian.row(3).norm(), 0.0);
  EXPECT_EQ(jacobian.row(4).norm(), 0.0);
}

// The strip's footprint by bisection is the scan of every cell, also with the source exactly a
// half width from a cell (the open support's edge) and off the cells' range.
TEST(TriangularSource, FootprintByBisectionIsTheScanOfEveryCell) {
  const Eigen::VectorXd x = DefaultCells();
  const double w = AreaMatchedHalfWidth(kDistance);
  const TriangularSource source(x, w);
  std::vector<double> positions = {-1.0, 0.0, 0.2, 0.7, 0.73, 1.2, 1.4, 3.0};
  for (const Eigen::Index j : {0, 17, 60, 139}) {
    positions.push_back(x(j) + w);
    positions.push_back(x(j) - w);
    positions.push_back(std::nextafter(x(j) + w, 0.0));
  }
  for (const double p : positions) {
    std::vector<Eigen::Index> scan;
    for (Eigen::Index j = 0; j < x.size(); ++j) {
      if (std::abs(x(j) - p) < w) scan.push_back(j);
    }
    EXPECT_EQ(source.Footprint(p), scan) << "x_a = " << p;
  }
}

// One cell's shape and Jacobian row are the whole vectors' entries, bit for bit, on the strip's
// triangle and on the panel's per-cell triangles.
TEST(TriangularSource, OneCellsShapeAndJacobianRowAreTheWholeVectors) {
  const Eigen::VectorXd x = DefaultCells();
  Eigen::VectorXd dy(140);
  for (Eigen::Index j = 0; j < 140; ++j) dy(j) = 0.002 * static_cast<double>(j % 40) - 0.04;
  const double w = AreaMatchedHalfWidth(kDistance);
  const TriangularSource strip(x, w);
  const TriangularSource panel = TriangularSource::AcrossThePass(x, dy, kDistance, w, 0.2);
  Eigen::VectorXd gain(140);
  for (Eigen::Index j = 0; j < 140; ++j) gain(j) = 0.5 + 0.37 * std::sin(0.3 * j);
  for (const TriangularSource* source : {&strip, &panel}) {
    for (const double p : {0.2, 0.7031, 1.2, x(40) + w}) {
      const SourceInput input(0.83, p);
      const Eigen::VectorXd shape = source->Shape(p);
      const Eigen::MatrixXd jacobian = source->Jacobian(gain, input);
      for (Eigen::Index j = 0; j < 140; ++j) {
        EXPECT_EQ(source->ShapeOf(j, p), shape(j)) << "cell " << j;
        EXPECT_EQ(source->JacobianRowOf(j, gain(j), input), jacobian.row(j)) << "cell " << j;
      }
    }
  }
}

// The bleached gain on some cells is SourceGain of Eigen's array exp over every cell there, bit
// for bit, whether the cells fall in its packets or (odd N) on the scalar tail; the other entries
// are left alone.
TEST(TriangularSource, BleachedGainOnCellsIsTheWholeVectorsExactly) {
  for (const Eigen::Index n : {140, 141, 7}) {
    Eigen::VectorXd absorption(n);
    Eigen::VectorXd dose(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      absorption(j) = j % 9 == 0 ? -0.1 : 20.0 + 13.0 * std::cos(0.7 * j);
      dose(j) = 0.9 * std::abs(std::sin(1.3 * j)) + 1e-4 * j;
    }
    constexpr double kRate = 3.7;
    const Eigen::VectorXd bleaching = (-kRate * dose.array()).exp();
    const Eigen::VectorXd whole = SourceGain(absorption, bleaching);
    std::vector<Eigen::Index> cells;
    for (Eigen::Index j = n % 2; j < n; j += 3) cells.push_back(j);
    cells.push_back(n - 1);
    Eigen::VectorXd gain = Eigen::VectorXd::Constant(n, -1.0);
    BleachedSourceGainOn(cells, absorption, dose, kRate, gain);
    for (Eigen::Index j = 0; j < n; ++j) {
      const bool on = std::find(cells.begin(), cells.end(), j) != cells.end();
      EXPECT_EQ(gain(j), on ? whole(j) : -1.0) << "N = " << n << ", cell " << j;
    }
  }
}

TEST(TriangularSource, RejectsANonPositiveHalfWidth) {
  EXPECT_THROW(TriangularSource(DefaultCells(), 0.0), std::invalid_argument);
  EXPECT_THROW(TriangularSource(DefaultCells(), -1.0), std::invalid_argument);
  try {
    const TriangularSource bad(DefaultCells(), -1e-300);  // std::to_string would say -0.000000
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "TriangularSource: half width = -1e-300 m must be finite and > 0");
  }
}

}  // namespace
}  // namespace curesim::control
