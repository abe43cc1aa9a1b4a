// The DEKF's panel parameters theta = (G, c): its per-cell form ("cell | theta", each cell carrying
// d(x, eta)/dtheta) against the joint EKF over (theta, every cell's x and eta) written out in full,
// with one (2 + 4N)-dimensional covariance; and G learnt from the camera on a closed loop whose
// model has the enthalpy 10 % wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "curesim/config/load.hpp"
#include "curesim/estimation/dekf_estimator.hpp"
#include "curesim/plant/physics.hpp"
#include "curesim/runner/run_scenario.hpp"
#include "support/config_helpers.hpp"

namespace curesim::estimation {
namespace {

constexpr int kCells = 4;
constexpr int kDim = 2 + 4 * kCells;  // (G, c), then (m, D, T, eta) per cell

config::Scenario SmallPanel() {
  config::Scenario s;
  s.target.length = 0.04;
  s.target.cells = kCells;
  s.actuator.x_start = 0.005;
  s.actuator.x_end = 0.035;
  config::DekfConfig& d = s.estimator.dekf;
  d.conduction = false;       // the cells interact through theta alone
  d.freeze_irradiance = 0.0;  // every cell's eta active
  d.thermal_gain_initial_std = 0.1;
  d.absorption_common_std = 0.2;
  config::ModelFromTruth(s);
  return s;
}

// A prior of the star form, with correlations everywhere it allows them.
DekfState StarPrior(const DekfCellModel& model) {
  DekfState state;
  state.frame_time_s = 1.0;
  state.source_position_m = 0.012;
  state.panel = Eigen::Vector2d(1.05 * model.thermal_gain(), 0.04);
  state.panel_covariance << 0.04, -0.003, -0.003, 0.02;
  for (int j = 0; j < kCells; ++j) {
    DekfCell cell;
    cell.state = CellState(0.9 - 0.05 * j, 0.05 + 0.02 * j, 299.0 + 0.2 * j);
    cell.absorption = 0.9 + 0.1 * j;
    cell.covariance << 1e-4, 2e-5, -3e-4,  //
        2e-5, 1e-4, 1e-4,                  //
        -3e-4, 1e-4, 4e-3;
    cell.covariance *= 1.0 + 0.2 * j;
    cell.sensitivity = Eigen::Vector3d(-0.02, 0.03 + 0.01 * j, 0.1);
    cell.absorption_variance = 0.01 + 0.005 * j;
    cell.panel_sensitivity << -0.01, 0.0,  //
        0.005, 0.02,                       //
        0.12 + 0.01 * j, 0.3,              //
        0.02, 1.0 - 0.1 * j;
    state.cells.push_back(cell);
  }
  return state;
}

// The prior's full covariance: cell blocks Sigma_j + Phi_j P Phi_j^T, Phi_j P Phi_k^T between
// cells, Phi_j P with theta.
Eigen::MatrixXd FullCovariance(const DekfState& s) {
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(kDim, kDim);
  p.topLeftCorner<2, 2>() = s.panel_covariance;
  for (int j = 0; j < kCells; ++j) {
    const DekfCell& a = s.cells[j];
    Eigen::Matrix4d sigma;
    sigma.topLeftCorner<3, 3>() = a.TotalCovariance();
    sigma.topRightCorner<3, 1>() = a.sensitivity * a.absorption_variance;
    sigma.bottomLeftCorner<1, 3>() = sigma.topRightCorner<3, 1>().transpose();
    sigma(3, 3) = a.absorption_variance;
    const int r = 2 + 4 * j;
    p.block<4, 2>(r, 0) = a.panel_sensitivity * s.panel_covariance;
    p.block<2, 4>(0, r) = p.block<4, 2>(r, 0).transpose();
    for (int k = 0; k < kCells; ++k) {
      const int c = 2 + 4 * k;
      p.block<4, 4>(r, c) =
          a.panel_sensitivity * s.panel_covariance * s.cells[k].panel_sensitivity.transpose();
    }
    p.block<4, 4>(r, r) += sigma;
  }
  return p;
}

TEST(DekfPanel, PerCellFormEqualsTheJointEkfWrittenOutInFull) {
  const config::Scenario s = SmallPanel();
  const DekfEstimator dekf(s);
  const DekfCellModel& model = dekf.model();
  const DekfState prior = StarPrior(model);
  signals::Measurement frame;
  frame.time_s = prior.frame_time_s + s.time.control_dt;
  frame.source_position_m = 0.018;
  frame.last_input = {250.0, 0.12};
  frame.temperature = Eigen::Vector4d(299.6, 300.3, 300.1, 299.9);
  const DekfState post = dekf.Update(prior, frame);

  // The joint EKF: the filter's interval (substeps with the source at their mid positions, the
  // random walks of m, T and eta), predicted and corrected over the whole state at once.
  const config::DekfConfig& c = s.estimator.dekf;
  const double dt = frame.time_s - prior.frame_time_s;
  const auto substeps = static_cast<int>(config::SubstepsPerPeriod(dt, s.time.plant_dt));
  const double h = dt / substeps;
  Eigen::MatrixXd flux(substeps, kCells);
  for (int k = 0; k < substeps; ++k) {
    const double position =
        prior.source_position_m +
        (k + 0.5) / substeps * (frame.source_position_m - prior.source_position_m);
    flux.row(k) = model.UnitPhotonFlux(position, frame.last_input.power_w).transpose();
  }
  Eigen::VectorXd z(kDim);
  z.head<2>() = prior.panel;
  Eigen::MatrixXd f = Eigen::MatrixXd::Identity(kDim, kDim);
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(kDim, kDim);
  Eigen::MatrixXd measure = Eigen::MatrixXd::Zero(kCells, kDim);
  for (int j = 0; j < kCells; ++j) {
    const int r = 2 + 4 * j;
    const std::vector<double> g(flux.col(j).data(), flux.col(j).data() + substeps);
    const CellPrediction pred =
        model.Predict(prior.cells[j].state, prior.cells[j].absorption, {g, h, 0.0}, prior.panel[0]);
    z.segment<3>(r) = pred.state;
    z[r + 3] = prior.cells[j].absorption;
    f.block<3, 3>(r, r) = pred.jacobian;
    f.block<3, 1>(r, r + 3) = pred.sensitivity;
    f.block<3, 1>(r, 0) = pred.gain_sensitivity;
    q(r, r) = c.monomer_noise_std * c.monomer_noise_std * dt;
    q(r + 2, r + 2) = c.temperature_noise_std * c.temperature_noise_std * dt;
    q(r + 3, r + 3) = c.absorption_noise_std * c.absorption_noise_std * dt;
    measure(j, r + 2) = 1.0;
  }
  const Eigen::MatrixXd p_prior = f * FullCovariance(prior) * f.transpose() + q;
  const double r = c.measurement_noise_std * c.measurement_noise_std;
  const Eigen::MatrixXd innovation_cov =
      measure * p_prior * measure.transpose() + r * Eigen::MatrixXd::Identity(kCells, kCells);
  const Eigen::MatrixXd gain = p_prior * measure.transpose() * innovation_cov.inverse();
  const Eigen::VectorXd joint = z + gain * (frame.temperature - measure * z);
  const Eigen::MatrixXd joint_cov = p_prior - gain * innovation_cov * gain.transpose();

  // The correction is not small (G moves by a few tenths of a percent, the cells visibly), and
  // the two agree to round-off.
  EXPECT_GT(std::abs(joint[0] - prior.panel[0]), 1e-4 * prior.panel[0]);
  EXPECT_NEAR(post.panel[0], joint[0], 1e-10 * joint[0]);
  EXPECT_NEAR(post.panel[1], joint[1], 1e-11);
  for (int j = 0; j < kCells; ++j) {
    const int row = 2 + 4 * j;
    const Eigen::Vector4d cell(post.cells[j].state[kMonomer], post.cells[j].state[kDose],
                               post.cells[j].state[kTemperature], post.cells[j].absorption);
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(cell[i], joint[row + i], 1e-10 * (1.0 + std::abs(joint[row + i])))
          << "cell " << j << ", entry " << i;
    }
  }
  // The posterior is of the star form again: rebuilt from the per-cell form, it is the joint
  // covariance, cross-cell blocks included.
  const Eigen::MatrixXd rebuilt = FullCovariance(post);
  for (int a = 0; a < kDim; ++a) {
    for (int b = 0; b < kDim; ++b) {
      const double scale = std::sqrt(std::abs(joint_cov(a, a) * joint_cov(b, b)));
      EXPECT_NEAR(rebuilt(a, b), joint_cov(a, b), 1e-9 * scale) << "(" << a << ", " << b << ")";
    }
  }
}

// The loop's model has the enthalpy 10 % high; estimating G brings the estimate back within a
// percent of the truth and the cure to the set point (docs/estimator.md, "Panel parameters").
TEST(DekfPanel, LearnsTheThermalGainOfAWrongModelInTheLoop) {
  const config::Scenario s =
      config::LoadScenarioFile(testing::SourcePath("scenarios/uneven.yaml"),
                               {{"model.material.enthalpy=8.8e4"},
                                {"estimator.dekf.thermal_gain_initial_std=0.1"},
                                {"estimator.dekf.absorption_common_std=0.2"}});
  const runner::ScenarioRun run = runner::RunScenario(s);
  const double true_gain = plant::ThermalGain(s.material);
  const double error = run.history.estimate_thermal_gain.back() / true_gain - 1.0;
  const double reported = run.history.estimate_thermal_gain_std.back() / true_gain;
  RecordProperty("thermal_gain_error", std::to_string(error));
  RecordProperty("thermal_gain_std", std::to_string(reported));
  EXPECT_LT(std::abs(error), 0.02);
  EXPECT_LT(std::abs(error), 4.0 * reported);
  EXPECT_NEAR(run.metrics.estimate_thermal_gain_error, error, 1e-15);
  EXPECT_LE(run.metrics.cure_rms_deviation, 0.02);
  EXPECT_LE(run.metrics.cure_max_deviation, 0.06);
  // Without it, the same model error is delivered in full: about 10 % of the set point.
  const config::Scenario known = config::LoadScenarioFile(
      testing::SourcePath("scenarios/uneven.yaml"), {{"model.material.enthalpy=8.8e4"}});
  EXPECT_GT(runner::RunScenario(known).metrics.cure_rms_deviation, 0.04);
}

}  // namespace
}  // namespace curesim::estimation
