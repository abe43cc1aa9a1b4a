// The state filter's Kalman recursions reach the steady-state (DARE) gain: on a generic small
// linear system, and inside the DEKF when the lamp is off and each cell's filter is linear and
// time-invariant. The DARE is solved independently, by structured doubling.
#include "curesim/estimation/kalman_step.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "curesim/estimation/dekf_estimator.hpp"
#include "support/riccati.hpp"

namespace curesim::estimation {
namespace {

TEST(KalmanStep, GainOfASmallLinearSystemConvergesToTheDareGain) {
  // Three states seen through the last one only; the coupling makes the pair observable.
  Mat<3> a;
  a << 0.95, 0.10, 0.00,  //
      0.00, 0.90, 0.05,   //
      0.20, 0.00, 0.85;
  Mat<3> q;
  q << 0.010, 0.002, 0.000,  //
      0.002, 0.020, 0.001,   //
      0.000, 0.001, 0.005;
  const Eigen::Matrix<double, 1, 3> h(0.0, 0.0, 1.0);
  const double r = 0.04;

  Mat<3> p = Mat<3>::Identity();  // any PSD start
  Vec<3> gain = Vec<3>::Zero();
  for (int k = 0; k < 2000; ++k) {
    const Mat<3> prior = PredictCovariance<3>(p, a, q);
    gain = ScalarGain<3>(prior, h, r);
    p = UpdateCovariance<3>(prior, h, r, gain);
  }
  const testing::SteadyStateFilter dare =
      testing::SolveFilterDareByDoubling(a, h, q, Eigen::MatrixXd::Constant(1, 1, r));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(gain[i], dare.gain(i, 0), 1e-8) << "gain " << i;
  // The DARE solution really solves the DARE.
  const Eigen::MatrixXd& ps = dare.prior_covariance;
  const Eigen::MatrixXd residual =
      a * ps * a.transpose() -
      a * ps * h.transpose() *
          (h * ps * h.transpose() + Eigen::MatrixXd::Constant(1, 1, r)).inverse() * h * ps *
          a.transpose() +
      q - ps;
  EXPECT_LT(residual.norm(), 1e-12);
}

TEST(KalmanStep, JosephUpdateKeepsTheCovarianceSymmetricPsd) {
  Mat<3> prior;
  prior << 4.0, 1.9999, 0.0,  //
      1.9999, 1.0, 0.0,       //
      0.0, 0.0, 1e-12;        // nearly singular
  const Eigen::Matrix<double, 1, 3> h(1.0, 0.0, 0.0);
  const Vec<3> gain = ScalarGain<3>(prior, h, 1e-10);
  const Mat<3> post = UpdateCovariance<3>(prior, h, 1e-10, gain);
  EXPECT_EQ((post - post.transpose()).norm(), 0.0);
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<Mat<3>>(post).eigenvalues().minCoeff(), -1e-15);
}

// The measured-coordinate forms equal the general ones value for value, whichever coordinate.
TEST(KalmanStep, CoordinateFormsEqualTheGeneralForms) {
  Mat<3> root;
  root << 0.9, -0.3, 0.2,  //
      0.1, 0.5, -0.7,      //
      -0.4, 0.6, 0.8;
  const Mat<3> prior = root * root.transpose() + 1e-3 * Mat<3>::Identity();
  const double r = 0.04;
  for (int i = 0; i < 3; ++i) {
    Eigen::Matrix<double, 1, 3> h = Eigen::Matrix<double, 1, 3>::Zero();
    h[i] = 1.0;
    double s_general = 0.0, s_coordinate = 0.0;
    const Vec<3> gain = ScalarGain<3>(prior, h, r, &s_general);
    const Vec<3> coordinate_gain = CoordinateGain<3>(prior, i, r, &s_coordinate);
    EXPECT_EQ(s_coordinate, s_general) << i;
    const Mat<3> general = UpdateCovariance<3>(prior, h, r, gain);
    const Mat<3> coordinate = UpdateCovarianceOfCoordinate<3>(prior, i, r, gain);
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(coordinate_gain[a], gain[a]) << i;
      for (int b = 0; b < 3; ++b) EXPECT_EQ(coordinate(a, b), general(a, b)) << i << a << b;
    }
  }
}

// A cell model's Jacobian A for a parameter s: the cell pattern (middle row (0, 1, 0), A_mT = 0)
// with entries that vary with s.
Mat<3> CellPatternJacobian(double s) {
  Mat<3> a;
  a << 0.9 + 0.01 * s, -0.3 * s, 0.0,  //
      0.0, 1.0, 0.0,                   //
      0.7 - s, 0.2 * s * s, 0.99;
  return a;
}

// The cell pattern's time update equals the general one value for value.
TEST(KalmanStep, CellCovariancePredictionEqualsTheGeneralForm) {
  Mat<3> root;
  root << 0.9, -0.3, 0.2,  //
      0.1, 0.5, -0.7,      //
      -0.4, 0.6, 0.8;
  const Mat<3> p = root * root.transpose() + 1e-3 * Mat<3>::Identity();
  Mat<3> q = Mat<3>::Zero();
  q(0, 0) = 1e-6;
  q(2, 2) = 2.5e-3;
  for (int k = 0; k < 50; ++k) {
    const Mat<3> a = CellPatternJacobian(0.1 * k);
    const Mat<3> general = PredictCovariance<3>(p, a, q);
    const Mat<3> cell = PredictCellCovariance(p, a, q);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) EXPECT_EQ(cell(i, j), general(i, j)) << k << i << j;
    }
  }
}

// The cell pattern's A V equals the general product value for value (V of one and two columns,
// with zeros among its entries as the filter's first frames have them).
TEST(KalmanStep, CellJacobianProductEqualsTheGeneralForm) {
  for (int k = 0; k < 50; ++k) {
    const double s = 0.1 * k;
    const Mat<3> a = CellPatternJacobian(s);
    Eigen::Matrix<double, 3, 2> v;
    v << -0.4 * s, 1.3, (k % 3 == 0) ? 0.0 : 2.0 - s, -0.6,  //
        0.5 * s - 1.0, (k % 2 == 0) ? 0.0 : 7.0;
    const Eigen::Matrix<double, 3, 2> general = a * v;
    const Eigen::Matrix<double, 3, 2> cell = ApplyCellJacobian<2>(a, v);
    const Vec<3> general_column = a * Vec<3>(v.col(1));
    const Vec<3> cell_column = ApplyCellJacobian<1>(a, Vec<3>(v.col(1)));
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 2; ++j) EXPECT_EQ(cell(i, j), general(i, j)) << k << i << j;
      EXPECT_EQ(cell_column[i], general_column[i]) << k << i;
    }
  }
}

// With the lamp off each cell's temperature channel is the scalar system
// T(k+1) = a T(k) + (known inputs) + w, y = T + v: its gain must reach the scalar DARE's. The
// DEKF's gain is read back from its posterior covariance, K = S H^T / r.
TEST(Dekf, TemperatureGainWithTheLampOffConvergesToTheDareGain) {
  config::Scenario s;
  s.target.cells = 4;
  const DekfEstimator dekf(s);
  const double r = std::pow(s.estimator.dekf.measurement_noise_std, 2);
  const double q = std::pow(s.estimator.dekf.temperature_noise_std, 2) * s.time.control_dt;
  const int substeps = 5;
  const double a =
      std::pow(1.0 - s.material.heat_loss * s.time.plant_dt / s.material.heat_capacity, substeps);

  signals::Measurement frame;
  frame.source_position_m = s.actuator.x_start;
  frame.temperature = Eigen::VectorXd::Constant(4, 298.0);
  DekfState state = dekf.Initial(frame);
  for (int k = 1; k <= 4000; ++k) {
    frame.time_s = k * s.time.control_dt;
    for (int j = 0; j < 4; ++j) frame.temperature[j] = 298.0 + 0.1 * std::sin(0.7 * k + j);
    state = dekf.Update(state, frame);
  }
  const Eigen::MatrixXd dare =
      testing::SolveFilterDareByDoubling(
          Eigen::MatrixXd::Constant(1, 1, a), Eigen::MatrixXd::Ones(1, 1),
          Eigen::MatrixXd::Constant(1, 1, q), Eigen::MatrixXd::Constant(1, 1, r))
          .gain;
  for (int j = 0; j < 4; ++j) {
    const DekfCell& cell = state.cells[j];
    EXPECT_NEAR(cell.covariance(kTemperature, kTemperature) / r, dare(0, 0), 1e-8) << "cell " << j;
    // Nothing reacts, so monomer and eta are untouched and eta is frozen (no random walk).
    EXPECT_EQ(state.estimate.monomer[j], 1.0);
    EXPECT_EQ(state.estimate.absorption[j], 1.0);
    EXPECT_EQ(cell.absorption_variance, std::pow(s.estimator.dekf.absorption_initial_std, 2));
  }
}

}  // namespace
}  // namespace curesim::estimation
