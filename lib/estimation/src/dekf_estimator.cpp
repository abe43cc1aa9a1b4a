// The dual EKF over the cells (see the header for the recursions).
#include "curesim/estimation/dekf_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>
#include <vector>

#include "curesim/estimation/absorption_fusion.hpp"
#include "curesim/estimation/kalman_step.hpp"
#include "curesim/plant/curing_plant.hpp"

namespace curesim::estimation {
namespace {

// Blocks of filter_state, each N long, then the two scalars.
enum Block { kBlockM, kBlockD, kBlockT, kBlockEta, kBlockPsiM, kBlockPsiD, kBlockPsiT, kBlocks };
// Columns of the packed covariance.
enum Column { kSmm, kSmD, kSmT, kSDD, kSDT, kSTT, kPeta, kColumns };

const Eigen::Matrix<double, 1, 3> kMeasureT(0.0, 0.0, 1.0);

Eigen::Matrix3d Unpack(const Eigen::MatrixXd& cov, Eigen::Index j) {
  Eigen::Matrix3d s;
  s << cov(j, kSmm), cov(j, kSmD), cov(j, kSmT),  //
      cov(j, kSmD), cov(j, kSDD), cov(j, kSDT),   //
      cov(j, kSmT), cov(j, kSDT), cov(j, kSTT);
  return s;
}

void Pack(const Eigen::Matrix3d& s, double p_eta, Eigen::MatrixXd& cov, Eigen::Index j) {
  cov(j, kSmm) = s(0, 0);
  cov(j, kSmD) = s(0, 1);
  cov(j, kSmT) = s(0, 2);
  cov(j, kSDD) = s(1, 1);
  cov(j, kSDT) = s(1, 2);
  cov(j, kSTT) = s(2, 2);
  cov(j, kPeta) = p_eta;
}

double& At(Eigen::VectorXd& f, Block block, Eigen::Index n, Eigen::Index j) {
  return f[block * n + j];
}
double At(const Eigen::VectorXd& f, Block block, Eigen::Index n, Eigen::Index j) {
  return f[block * n + j];
}

// The controller's view: m, eta and their standard deviations (total, eta's share included).
// The eta estimates of the cells the source has passed (centre at or behind it) are fused across
// neighbours (absorption_fusion.hpp); the cells ahead keep their own, so the fusion's prior that
// neighbours are alike is not extrapolated into cells the camera has not yet seen react. Each
// cell's m follows its eta's change along the sensitivity psi_m, as in the filter's coupling term.
void FillEstimate(DekfState& state, const Eigen::VectorXd& cell_centres, double variation_weight) {
  const Eigen::Index n = cell_centres.size();
  const Eigen::VectorXd& f = state.filter_state;
  const double source_position = f[kBlocks * n + 1];
  const Eigen::Index passed =
      std::distance(cell_centres.begin(),
                    std::upper_bound(cell_centres.begin(), cell_centres.end(), source_position));
  FusedAbsorption fused{f.segment(kBlockEta * n, n), state.covariance.col(kPeta)};
  if (passed > 0) {
    const FusedAbsorption head = FuseAbsorption(fused.absorption.head(passed),
                                                fused.variance.head(passed), variation_weight);
    fused.absorption.head(passed) = head.absorption;
    fused.variance.head(passed) = head.variance;
  }
  signals::Estimate& e = state.estimate;
  e.monomer.resize(n);
  e.absorption = fused.absorption;
  e.monomer_std.resize(n);
  e.absorption_std = fused.variance.cwiseMax(0.0).cwiseSqrt();
  for (Eigen::Index j = 0; j < n; ++j) {
    const double psi_m = At(f, kBlockPsiM, n, j);
    const double shift = fused.absorption[j] - At(f, kBlockEta, n, j);
    e.monomer[j] = std::clamp(At(f, kBlockM, n, j) + psi_m * shift, 0.0, 1.0);
    e.monomer_std[j] =
        std::sqrt(std::max(0.0, state.covariance(j, kSmm) + psi_m * psi_m * fused.variance[j]));
  }
}

// The scenario as the filter sees it: its own cells, each a group of the plant's.
config::Scenario FilterGrid(const config::Scenario& scenario) {
  const int group = config::DekfCellGroup(scenario);
  if (scenario.target.cells % group != 0) {
    throw std::logic_error("dekf: estimator.dekf.cell_size does not divide the plant's cells");
  }
  config::Scenario filter = scenario;
  filter.target.cells = scenario.target.cells / group;
  return filter;
}

}  // namespace

DekfEstimator::DekfEstimator(const config::Scenario& scenario)
    : model_(FilterGrid(scenario)),
      config_(scenario.estimator.dekf),
      model_step_s_(scenario.time.plant_dt),
      cells_(static_cast<int>(model_.cell_centres().size())),
      group_(config::DekfCellGroup(scenario)),
      plant_centres_(plant::CellCentres(scenario.target.length, scenario.target.cells)) {}

Eigen::VectorXd DekfEstimator::FilterPixels(const Eigen::VectorXd& pixels) const {
  if (pixels.size() != static_cast<Eigen::Index>(cells_) * group_) {
    throw std::logic_error("dekf: frame size differs from the number of cells");
  }
  if (group_ == 1) return pixels;
  return pixels.reshaped(group_, cells_).colwise().mean().transpose();
}

Eigen::VectorXd DekfEstimator::ToPlantCells(const Eigen::VectorXd& filter) const {
  if (group_ == 1) return filter;
  const Eigen::VectorXd& centres = model_.cell_centres();
  const std::vector<double> x(centres.begin(), centres.end());
  const std::vector<double> values(filter.begin(), filter.end());
  Eigen::VectorXd plant(plant_centres_.size());
  for (Eigen::Index i = 0; i < plant.size(); ++i) {
    plant[i] = plant::InterpolatePiecewiseLinear(x, values, plant_centres_[i]);
  }
  return plant;
}

void DekfEstimator::PublishEstimate(DekfState& state) const {
  FillEstimate(state, model_.cell_centres(), config_.absorption_variation_weight);
  signals::Estimate& e = state.estimate;
  e.monomer = ToPlantCells(e.monomer);
  e.absorption = ToPlantCells(e.absorption);
  e.monomer_std = ToPlantCells(e.monomer_std);
  e.absorption_std = ToPlantCells(e.absorption_std);
}

DekfState DekfEstimator::Initial(const signals::Measurement& first_frame) const {
  const Eigen::Index n = cells_;
  const Eigen::VectorXd pixels = FilterPixels(first_frame.temperature);
  DekfState state;
  state.filter_state = Eigen::VectorXd::Zero(kBlocks * n + 2);
  state.filter_state.segment(kBlockM * n, n).setOnes();
  // The film starts at one temperature up to `initial_temperature_spread`: each cell's prior is
  // the frame's mean over the panel, which the cell's own pixel then updates.
  const double r = PixelVariance();
  const double prior_variance =
      config_.initial_temperature_spread * config_.initial_temperature_spread + r / n;
  const double mean_temperature = pixels.mean();
  const double t_variance = prior_variance * r / (prior_variance + r);
  state.filter_state.segment(kBlockT * n, n) =
      (pixels.array() * prior_variance + mean_temperature * r) / (prior_variance + r);
  state.filter_state.segment(kBlockEta * n, n).setOnes();
  state.filter_state[kBlocks * n] = first_frame.time_s;
  state.filter_state[kBlocks * n + 1] = first_frame.source_position_m;
  const double p_eta = config_.absorption_initial_std * config_.absorption_initial_std;
  state.covariance = Eigen::MatrixXd::Zero(n, kColumns);
  state.covariance.col(kSTT).setConstant(t_variance);
  state.covariance.col(kPeta).setConstant(p_eta);
  PublishEstimate(state);
  return state;
}

DekfState DekfEstimator::Update(const DekfState& prior, const signals::Measurement& frame) const {
  const Eigen::Index n = cells_;
  const Eigen::VectorXd& f0 = prior.filter_state;
  if (f0.size() != kBlocks * n + 2 || prior.covariance.rows() != n) {
    throw std::logic_error("dekf: state of the wrong size");
  }
  const Eigen::VectorXd pixels = FilterPixels(frame.temperature);
  const double t_prev = f0[kBlocks * n];
  const double x_prev = f0[kBlocks * n + 1];
  const double dt = frame.time_s - t_prev;
  if (!(dt > 0.0)) throw std::logic_error("dekf: frames must advance in time");

  // The source over the interval: S substeps, each at its mid position.
  const int substeps = plant::SubstepsPerPeriod(dt, model_step_s_);
  const double h = dt / substeps;
  const double power = frame.last_input.power_w;
  Eigen::MatrixXd flux(substeps, n);  // column j: g_s of cell j
  for (int s = 0; s < substeps; ++s) {
    const double position = x_prev + (s + 0.5) / substeps * (frame.source_position_m - x_prev);
    flux.row(s) = model_.UnitPhotonFlux(position, power).transpose();
  }

  const double r = PixelVariance();
  Eigen::Matrix3d q = Eigen::Matrix3d::Zero();
  q(kMonomer, kMonomer) = config_.monomer_noise_std * config_.monomer_noise_std * dt;
  q(kTemperature, kTemperature) =
      config_.temperature_noise_std * config_.temperature_noise_std * dt;
  const double q_eta = config_.absorption_noise_std * config_.absorption_noise_std * dt;

  // Conduction: a known input per cell, from the posterior temperatures at t_(k-1), sub-stepped
  // over the interval (stable wherever the plant's FTCS is; held over it, it is not at 1 mm cells).
  const Eigen::VectorXd conduction =
      model_.ConductionPerSubstep(f0.segment(kBlockT * n, n), h, substeps);

  DekfState post;
  post.filter_state = f0;
  post.covariance = prior.covariance;
  Eigen::VectorXd& f = post.filter_state;
  for (Eigen::Index j = 0; j < n; ++j) {
    const CellState x(At(f0, kBlockM, n, j), At(f0, kBlockD, n, j), At(f0, kBlockT, n, j));
    const double eta = At(f0, kBlockEta, n, j);
    const Eigen::Vector3d psi(At(f0, kBlockPsiM, n, j), At(f0, kBlockPsiD, n, j),
                              At(f0, kBlockPsiT, n, j));
    const Eigen::Matrix3d sigma = Unpack(prior.covariance, j);
    const double p_eta = prior.covariance(j, kPeta);
    const CellDrive drive{
        {flux.col(j).data(), static_cast<std::size_t>(substeps)}, h, conduction[j]};

    // Time update of both filters.
    const CellPrediction pred = model_.Predict(x, eta, drive);
    Eigen::Vector3d psi_prior = pred.jacobian * psi + pred.sensitivity;
    Eigen::Matrix3d sigma_prior = PredictCovariance<3>(sigma, pred.jacobian, q);
    const bool active = model_.PeakFraction(flux.col(j).mean()) >= config_.freeze_irradiance;
    double p_eta_prior = p_eta;
    if (active && q_eta > 0.0) {
      // eta's random walk leaves the cross-covariance psi- P unchanged: re-split the joint
      // covariance so that it still reads S- + psi- P- psi-^T with cross-covariance psi- P-.
      p_eta_prior = p_eta + q_eta;
      const double keep = p_eta / p_eta_prior;
      sigma_prior += psi_prior * psi_prior.transpose() * (p_eta * (1.0 - keep));
      psi_prior *= keep;
    }

    // Measurement update: the state filter given eta, then eta through the sensitivity.
    const double innovation = pixels[j] - pred.state[kTemperature];
    double s_x = 0.0;
    const Eigen::Vector3d gain = ScalarGain<3>(sigma_prior, kMeasureT, r, &s_x);
    const Eigen::Matrix3d sigma_post = UpdateCovariance<3>(sigma_prior, kMeasureT, r, gain);
    const Eigen::Vector3d psi_post = psi_prior - gain * psi_prior[kTemperature];
    double eta_post = eta;
    double p_eta_post = p_eta_prior;
    if (active) {
      const double c = psi_prior[kTemperature];
      const double s = s_x + c * c * p_eta_prior;
      eta_post = std::clamp(eta + p_eta_prior * c / s * innovation, config_.absorption_min,
                            config_.absorption_max);
      p_eta_post = p_eta_prior * s_x / s;
    }
    CellState x_post = pred.state + gain * innovation + psi_post * (eta_post - eta);
    x_post[kMonomer] = std::clamp(x_post[kMonomer], 0.0, 1.0);
    x_post[kDose] = std::max(0.0, x_post[kDose]);

    At(f, kBlockM, n, j) = x_post[kMonomer];
    At(f, kBlockD, n, j) = x_post[kDose];
    At(f, kBlockT, n, j) = x_post[kTemperature];
    At(f, kBlockEta, n, j) = eta_post;
    At(f, kBlockPsiM, n, j) = psi_post[kMonomer];
    At(f, kBlockPsiD, n, j) = psi_post[kDose];
    At(f, kBlockPsiT, n, j) = psi_post[kTemperature];
    Pack(sigma_post, p_eta_post, post.covariance, j);
  }
  f[kBlocks * n] = frame.time_s;
  f[kBlocks * n + 1] = frame.source_position_m;
  PublishEstimate(post);
  return post;
}

Eigen::Matrix3d DekfCell::TotalCovariance() const {
  return covariance + sensitivity * sensitivity.transpose() * absorption_variance;
}

DekfCell ReadDekfCell(const DekfState& state, Eigen::Index j) {
  const Eigen::Index n = state.covariance.rows();
  const Eigen::VectorXd& f = state.filter_state;
  DekfCell cell;
  cell.state = CellState(At(f, kBlockM, n, j), At(f, kBlockD, n, j), At(f, kBlockT, n, j));
  cell.absorption = At(f, kBlockEta, n, j);
  cell.sensitivity =
      Eigen::Vector3d(At(f, kBlockPsiM, n, j), At(f, kBlockPsiD, n, j), At(f, kBlockPsiT, n, j));
  cell.covariance = Unpack(state.covariance, j);
  cell.absorption_variance = state.covariance(j, kPeta);
  return cell;
}

}  // namespace curesim::estimation
