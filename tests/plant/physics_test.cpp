// The shared physics helpers against closed forms and numerical integrals.
#include "curesim/plant/physics.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace curesim::plant {
namespace {

TEST(Physics, BleachRateIsHalfQuantumYieldTimesAbsorptivityOrZeroWithoutBleaching) {
  config::MaterialConfig m;
  EXPECT_EQ(BleachRate(m), 0.5 * m.quantum_yield * m.absorptivity);
  m.bleaching = false;
  EXPECT_EQ(BleachRate(m), 0.0);
}

// E = integral over the step of sqrt(I_p) exp(-a (D + I_p t)) dt, here by the midpoint rule.
TEST(Physics, ExposureOverStepIsTheIntegralOfTheBleachedRate) {
  const double ip = 2e-3, dose = 0.4, a = 150.0, dt = 0.5;
  const int n = 100000;
  double integral = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = (i + 0.5) * dt / n;
    integral += std::sqrt(ip) * std::exp(-a * (dose + ip * t)) * dt / n;
  }
  const StepExposure e = ExposureOverStep(ip, dose, a, dt);
  EXPECT_NEAR(e.exposure, integral, 1e-9 * integral);
  EXPECT_EQ(e.exposure, e.unbleached * e.bleach_factor);
  // Without bleaching it is sqrt(I_p) dt.
  EXPECT_EQ(ExposureOverStep(ip, dose, 0.0, dt).exposure, std::sqrt(ip) * dt);
}

TEST(Physics, OneMinusExpOverYIsSmoothThroughZero) {
  for (const double y : {1e-9, 1e-8, 2e-8, 1e-6}) {
    EXPECT_NEAR(OneMinusExpOverY(y), 1.0 - y / 2 + y * y / 6, 1e-15) << y;
  }
}

TEST(Physics, MirrorLaplacianMirrorsTheEndCells) {
  const Eigen::VectorXd t = (Eigen::VectorXd(4) << 1.0, 2.0, 4.0, 8.0).finished();
  EXPECT_EQ(MirrorLaplacian(t, 0), 1.0);   // 1 - 2 + 2
  EXPECT_EQ(MirrorLaplacian(t, 1), 1.0);   // 1 - 4 + 4
  EXPECT_EQ(MirrorLaplacian(t, 3), -4.0);  // 4 - 16 + 8
  EXPECT_EQ(MirrorLaplacian(Eigen::VectorXd::Constant(1, 3.0), 0), 0.0);
}

}  // namespace
}  // namespace curesim::plant
