// The dual EKF over the cells (see the header for the recursions and their steps).
#include "curesim/estimation/dekf_estimator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "curesim/estimation/absorption_fusion.hpp"
#include "curesim/estimation/kalman_step.hpp"
#include "curesim/plant/grid.hpp"
#include "curesim/plant/physics.hpp"

namespace curesim::estimation {
namespace {

// What drives every cell from frame k-1 to frame k.
struct Interval {
  int substeps = 1;
  double substep_s = 0.0;          // h
  Eigen::MatrixXd unit_flux;       // N x substeps, row j: g_s of cell j
  Eigen::VectorXd mean_unit_flux;  // over the substeps, of each cell
  double freeze_unit_flux = 0.0;   // freeze_irradiance of the full-power peak, as a unit flux
  Eigen::VectorXd conduction_k;    // u of each cell, per substep
  Eigen::Matrix3d process_noise;   // Q
  double absorption_noise = 0.0;   // q_eta^2 dt
  double pixel_variance = 0.0;     // r
};

// Step 1 of one cell: x-, S-, psi-, P- = P until eta walks, and phi-.
struct Prior {
  CellState state;
  Eigen::Matrix3d covariance;
  Eigen::Vector3d sensitivity;
  double absorption_variance = 0.0;
  Eigen::Matrix<double, 4, 2> panel_sensitivity;
};

// Step 3, the state filter's measurement update given eta.
struct StateCorrection {
  double innovation = 0.0;           // e
  double innovation_variance = 0.0;  // s_x
  Eigen::Vector3d gain;              // K
  Eigen::Matrix3d covariance;        // S
  Eigen::Vector3d sensitivity;       // psi
};

// Step 4, eta's: the corrected eta, its variance, and the gain K_eta (0 for a frozen cell).
struct AbsorptionCorrection {
  double absorption = 1.0;
  double variance = 0.0;
  double gain = 0.0;
};

// What theta's update (4') needs of one cell's steps 1-5.
struct PanelEvidence {
  double innovation = 0.0;            // e
  double innovation_variance = 0.0;   // s of the joint (x, eta) filter
  Eigen::RowVector2d panel_coupling;  // C = Phi-_T
};

using PanelSensitivity = Eigen::Matrix<double, 4, 2>;
inline constexpr int kThermalGain = 0;  // theta's entries
inline constexpr int kAbsorptionOffset = 1;

// The source over the interval (S substeps, each at its mid position), the noise the interval
// adds, and conduction: a known input per cell, from the posterior temperatures at t_(k-1),
// sub-stepped over the interval (stable wherever the plant's FTCS is; held over it, it is not at
// 1 mm cells).
Interval PrepareInterval(const DekfCellModel& model, const config::DekfConfig& c,
                         double model_step_s, double pixel_variance, const DekfState& state,
                         const signals::Measurement& frame) {
  const double dt = frame.time_s - state.frame_time_s;
  if (!(dt > 0.0)) throw std::logic_error("dekf: frames must advance in time");
  const auto n = static_cast<Eigen::Index>(state.cells.size());
  Interval in;
  in.substeps = static_cast<int>(config::SubstepsPerPeriod(dt, model_step_s));
  in.substep_s = dt / in.substeps;
  const double x_prev = state.source_position_m;
  const double y_prev = state.source_position_y_m;
  in.unit_flux.resize(n, in.substeps);
  for (int s = 0; s < in.substeps; ++s) {
    const double fraction = (s + 0.5) / in.substeps;
    const double position = x_prev + fraction * (frame.source_position_m - x_prev);
    if (model.is_panel()) {
      const double position_y = y_prev + fraction * (frame.source_position_y_m - y_prev);
      model.UnitPhotonFlux(position, position_y, frame.last_input.power_w, in.unit_flux.col(s));
    } else {
      model.UnitPhotonFlux(position, frame.last_input.power_w, in.unit_flux.col(s));
    }
  }
  // The substeps summed in order, across the cells in vector code.
  in.mean_unit_flux = in.unit_flux.col(0);
  for (int s = 1; s < in.substeps; ++s) in.mean_unit_flux += in.unit_flux.col(s);
  in.mean_unit_flux /= in.substeps;
  in.freeze_unit_flux = model.UnitFluxAtPeakFraction(c.freeze_irradiance);
  in.process_noise.setZero();
  in.process_noise(kMonomer, kMonomer) = c.monomer_noise_std * c.monomer_noise_std * dt;
  in.process_noise(kTemperature, kTemperature) =
      c.temperature_noise_std * c.temperature_noise_std * dt;
  in.absorption_noise = c.absorption_noise_std * c.absorption_noise_std * dt;
  in.pixel_variance = pixel_variance;
  Eigen::VectorXd temperature(n);
  for (Eigen::Index j = 0; j < n; ++j) temperature[j] = state.cells[j].state[kTemperature];
  in.conduction_k = model.ConductionPerSubstep(temperature, in.substep_s, in.substeps);
  return in;
}

// Step 1 (and 1' when the panel's parameters are estimated) from the cell's prediction `pred`.
Prior Predict(const CellPrediction& pred, const DekfCell& cell, const Interval& in, bool panel) {
  Prior prior;
  prior.state = pred.state;
  prior.sensitivity = ApplyCellJacobian<1>(pred.jacobian, cell.sensitivity) + pred.sensitivity;
  prior.covariance = PredictCellCovariance(cell.covariance, pred.jacobian, in.process_noise);
  prior.absorption_variance = cell.absorption_variance;
  if (!panel) {
    prior.panel_sensitivity.setZero();
    return prior;
  }
  const PanelSensitivity& phi = cell.panel_sensitivity;
  prior.panel_sensitivity.topRows<3>() =
      ApplyCellJacobian<2>(pred.jacobian, phi.topRows<3>()) + pred.sensitivity * phi.row(3);
  prior.panel_sensitivity.block<3, 1>(0, kThermalGain) += pred.gain_sensitivity;
  prior.panel_sensitivity.row(3) = phi.row(3);
  return prior;
}

// Step 2: the cell's mean unit-absorption irradiance over the interval is too low to tell eta.
bool Frozen(const Interval& in, Eigen::Index j) {
  return !(in.mean_unit_flux[j] >= in.freeze_unit_flux);
}

// Step 2, an active cell: eta's random walk leaves the cross-covariance psi- P unchanged, so the
// joint covariance is re-split to read S- + psi- P- psi-^T with cross-covariance psi- P-.
void WalkAbsorption(double absorption_noise, Prior& prior) {
  const double p_eta = prior.absorption_variance;
  prior.absorption_variance = p_eta + absorption_noise;
  const double keep = p_eta / prior.absorption_variance;
  prior.covariance += prior.sensitivity * prior.sensitivity.transpose() * (p_eta * (1.0 - keep));
  prior.sensitivity *= keep;
}

// Step 3.
StateCorrection CorrectState(const Prior& prior, double pixel, double r) {
  StateCorrection out;
  out.innovation = pixel - prior.state[kTemperature];
  out.gain = CoordinateGain<3>(prior.covariance, kTemperature, r, &out.innovation_variance);
  out.covariance = UpdateCovarianceOfCoordinate<3>(prior.covariance, kTemperature, r, out.gain);
  out.sensitivity = prior.sensitivity - out.gain * prior.sensitivity[kTemperature];
  return out;
}

// Step 4, an active cell; a frozen one keeps eta and P-.
AbsorptionCorrection CorrectAbsorption(double absorption, const Prior& prior,
                                       const StateCorrection& state, const config::DekfConfig& c) {
  const double c_eta = prior.sensitivity[kTemperature];
  const double p_eta = prior.absorption_variance;
  const double s = state.innovation_variance + c_eta * c_eta * p_eta;
  const double gain = p_eta * c_eta / s;
  return {std::clamp(absorption + gain * state.innovation, c.absorption_min, c.absorption_max),
          p_eta * state.innovation_variance / s, gain};
}

// The guards on a cell's state after a correction: m in [0, 1], D >= 0.
void KeepStateInBounds(CellState& state) {
  state[kMonomer] = std::clamp(state[kMonomer], 0.0, 1.0);
  state[kDose] = std::max(0.0, state[kDose]);
}

// Step 5: the state follows eta's correction along the sensitivity.
DekfCell Couple(double absorption, const Prior& prior, const StateCorrection& state,
                const AbsorptionCorrection& eta, bool panel) {
  CellState x = prior.state + state.gain * state.innovation +
                state.sensitivity * (eta.absorption - absorption);
  KeepStateInBounds(x);
  PanelSensitivity phi = PanelSensitivity::Zero();
  if (panel) {
    // 3': the joint gain on (x, eta) is (K + psi K_eta, K_eta).
    Eigen::Vector4d joint_gain;
    joint_gain.head<3>() = state.gain + state.sensitivity * eta.gain;
    joint_gain[3] = eta.gain;
    phi = prior.panel_sensitivity - joint_gain * prior.panel_sensitivity.row(kTemperature);
  }
  // Every member given, so that nothing is zeroed first.
  return {x, eta.absorption, state.sensitivity, state.covariance, eta.variance, phi};
}

// Steps 1 and 2 (and 1' when `panel`) of cell j from its prediction at the prior G.
Prior PrepareCell(const Interval& in, Eigen::Index j, const CellPrediction& pred,
                  const DekfCell& cell, bool panel) {
  Prior prior = Predict(pred, cell, in, panel);
  if (!Frozen(in, j) && in.absorption_noise > 0.0) WalkAbsorption(in.absorption_noise, prior);
  return prior;
}

// Steps 3-5 (and 3' when `panel`) of cell j from its prior, appended to `posts`.
PanelEvidence CorrectCell(const config::DekfConfig& c, const Interval& in, Eigen::Index j,
                          const Prior& prior, const DekfCell& cell, double pixel, bool panel,
                          std::vector<DekfCell>& posts) {
  const bool frozen = Frozen(in, j);
  const StateCorrection state = CorrectState(prior, pixel, in.pixel_variance);
  const AbsorptionCorrection eta =
      frozen ? AbsorptionCorrection{cell.absorption, prior.absorption_variance, 0.0}
             : CorrectAbsorption(cell.absorption, prior, state, c);
  posts.push_back(Couple(cell.absorption, prior, state, eta, panel));
  const double c_eta = prior.sensitivity[kTemperature];
  return {state.innovation,
          state.innovation_variance + (frozen ? 0.0 : c_eta * c_eta * prior.absorption_variance),
          prior.panel_sensitivity.row(kTemperature)};
}

// Steps 4' and 5': theta from every cell's innovation, and the cells along their sensitivities.
void CorrectPanel(const std::vector<PanelEvidence>& evidence, const config::DekfConfig& c,
                  DekfState& post) {
  Eigen::Matrix2d information = Eigen::Matrix2d::Zero();
  Eigen::Vector2d weighted = Eigen::Vector2d::Zero();
  for (const PanelEvidence& u : evidence) {
    const Eigen::Vector2d coupling = u.panel_coupling.transpose() / u.innovation_variance;
    information += coupling * u.panel_coupling;
    weighted += coupling * u.innovation;
  }
  const Eigen::Matrix2d& prior = post.panel_covariance;
  const Eigen::Matrix2d covariance =
      Symmetrised<2>(prior * (Eigen::Matrix2d::Identity() + information * prior).inverse());
  const Eigen::Vector2d change = covariance * weighted;
  post.panel += change;
  post.panel_covariance = covariance;
  for (DekfCell& cell : post.cells) {
    const Eigen::Vector4d shift = cell.panel_sensitivity * change;
    cell.state += shift.head<3>();
    KeepStateInBounds(cell.state);
    cell.absorption = std::clamp(cell.absorption + shift[3], c.absorption_min, c.absorption_max);
  }
}

// The cells the source has passed after the frame that finds it at (x_a, y_a), coming from
// `x_previous` (the header's rule; `first`: the first frame). Monotone on a panel; on a strip the
// cells with centre <= x_a, which the strip's source, only ever moving forward, never leaves.
void MarkPassed(const DekfCellModel& model, double x_previous, double x_a, double y_a, bool first,
                std::vector<bool>& passed) {
  const Eigen::VectorXd& x = model.cell_centres();
  const Eigen::Index nx = model.columns();
  passed.resize(static_cast<std::size_t>(nx * model.rows()), false);
  if (!model.is_panel()) {
    // The centres increase along x: those <= x_a are a head, found by bisection.
    const auto head = std::upper_bound(x.begin(), x.end(), x_a) - x.begin();
    std::fill(passed.begin(), passed.begin() + head, true);
    std::fill(passed.begin() + head, passed.end(), false);
    return;
  }
  const double direction = first ? 1.0 : (x_a > x_previous ? 1.0 : (x_a < x_previous ? -1.0 : 0.0));
  if (direction == 0.0) return;  // at rest or turning: nothing newly behind the source
  const Eigen::VectorXd& y = model.row_centres();
  const double reach = model.source_distance();
  for (Eigen::Index i = 0; i < model.rows(); ++i) {
    if (!(std::abs(y[i] - y_a) <= reach)) continue;
    for (Eigen::Index j = 0; j < nx; ++j) {
      if (direction * (x_a - x[j]) >= 0.0) passed[i * nx + j] = true;
    }
  }
}

// The panel fusion's stopping tolerance in the filter: 1e-3 in ln eta (0.1 % of eta), far inside
// the 10 % the estimate is held to, and a fifth of a panel run's time less than at the solver's
// default 1e-4 (docs/estimator.md section 9).
constexpr GridFusionOptions kPanelFusion{1.0e-3};

// Step 6, the controller's view: m, eta and their standard deviations (total, eta's share
// included). The eta estimates of the cells the source has passed (`state.passed`) are fused
// across neighbours (absorption_fusion.hpp); the cells ahead keep their own, so the fusion's
// prior that neighbours are alike is not extrapolated into cells the camera has not yet seen
// react. Each cell's m follows its eta's change along the sensitivity psi_m, as in the filter's
// coupling term. On a panel the fusion starts from `previous`, the prior frame's iterate (none at
// the first frame).
void FillEstimate(DekfState& state, const GridFusionIterate* previous, const DekfCellModel& model,
                  double variation_weight) {
  const Eigen::Matrix2d& p_panel = state.panel_covariance;
  const std::vector<DekfCell>& cells = state.cells;
  const auto n = static_cast<Eigen::Index>(cells.size());
  FusedAbsorption fused{Eigen::VectorXd(n), Eigen::VectorXd(n)};
  for (Eigen::Index j = 0; j < n; ++j) {
    fused.absorption[j] = cells[j].absorption;
    fused.variance[j] = cells[j].absorption_variance;
  }
  if (model.is_panel()) {
    GridFusion grid = FuseAbsorptionOnGrid(fused.absorption, fused.variance,
                                           {model.columns(), model.rows(), state.passed},
                                           variation_weight, kPanelFusion, previous);
    fused = std::move(grid.fused);
    state.fusion = std::move(grid.iterate);
    state.fusion_status = grid.status;
    state.fusion_iterations = grid.iterations;
  } else {
    // On a strip the cells passed are a head: those with centre <= x_a.
    const auto passed =
        static_cast<Eigen::Index>(std::count(state.passed.begin(), state.passed.end(), true));
    if (passed > 0) {
      const FusedAbsorption head = FuseAbsorption(fused.absorption.head(passed),
                                                  fused.variance.head(passed), variation_weight);
      fused.absorption.head(passed) = head.absorption;
      fused.variance.head(passed) = head.variance;
    }
  }
  signals::Estimate& e = state.estimate;
  e.monomer.resize(n);
  e.monomer_std.resize(n);
  e.absorption_std = fused.variance.cwiseMax(0.0).cwiseSqrt();
  for (Eigen::Index j = 0; j < n; ++j) {
    const DekfCell& cell = cells[j];
    const double psi_m = cell.sensitivity[kMonomer];
    const double shift = fused.absorption[j] - cell.absorption;
    e.monomer[j] = std::clamp(cell.state[kMonomer] + psi_m * shift, 0.0, 1.0);
    // phi_m P_theta phi_m^T by scalars, in the order of Eigen's 1 x 2 products (whose packets
    // went through memory here, stalling on the store).
    const double phi_g = cell.panel_sensitivity(kMonomer, kThermalGain);
    const double phi_c = cell.panel_sensitivity(kMonomer, kAbsorptionOffset);
    const double row_g = phi_g * p_panel(0, 0) + phi_c * p_panel(1, 0);
    const double row_c = phi_g * p_panel(0, 1) + phi_c * p_panel(1, 1);
    const double panel_share = row_g * phi_g + row_c * phi_c;
    e.monomer_std[j] =
        std::sqrt(std::max(0.0, cell.covariance(kMonomer, kMonomer) +
                                    psi_m * psi_m * fused.variance[j] + panel_share));
  }
  e.absorption = std::move(fused.absorption);
  e.thermal_gain = state.panel[kThermalGain];
  e.thermal_gain_std = std::sqrt(p_panel(kThermalGain, kThermalGain));
}

// The scenario as the filter sees it: its own cells, each a group of the plant's.
config::Scenario FilterGrid(const config::Scenario& scenario) {
  const int group = config::DekfCellGroup(scenario);
  const int across = config::DekfCellGroupAcross(scenario);
  if (scenario.target.cells % group != 0 || scenario.target.cells_across % across != 0 ||
      (scenario.target.cells_across > 1 && scenario.target.cells_across / across < 2)) {
    throw std::logic_error("dekf: estimator.dekf.cell_size does not divide the plant's cells");
  }
  config::Scenario filter = scenario;
  filter.target.cells = scenario.target.cells / group;
  filter.target.cells_across = scenario.target.cells_across / across;
  return filter;
}

// Linear interpolation of the samples `values` at `from` (sorted) to the points `to`.
Eigen::VectorXd Resample(const Eigen::VectorXd& from, const Eigen::VectorXd& values,
                         const Eigen::VectorXd& to) {
  const std::vector<double> x(from.begin(), from.end());
  const std::vector<double> v(values.begin(), values.end());
  Eigen::VectorXd out(to.size());
  for (Eigen::Index i = 0; i < to.size(); ++i) {
    out[i] = plant::InterpolatePiecewiseLinear(x, v, to[i]);
  }
  return out;
}

}  // namespace

DekfEstimator::DekfEstimator(const config::Scenario& scenario)
    : model_(FilterGrid(scenario)),
      config_(scenario.estimator.dekf),
      model_step_s_(scenario.time.plant_dt),
      cells_(static_cast<int>(model_.columns() * model_.rows())),
      group_x_(config::DekfCellGroup(scenario)),
      group_y_(config::DekfCellGroupAcross(scenario)),
      group_(group_x_ * group_y_),
      plant_centres_(plant::CellCentres(scenario.target.length, scenario.target.cells)),
      plant_rows_(plant::RowCentres(scenario.target)) {}

const Eigen::VectorXd& DekfEstimator::FilterPixels(const Eigen::VectorXd& pixels,
                                                   Eigen::VectorXd& grouped) const {
  if (pixels.size() != static_cast<Eigen::Index>(cells_) * group_) {
    throw std::logic_error("dekf: frame size differs from the number of cells");
  }
  if (group_ == 1) return pixels;
  if (!model_.is_panel()) {
    grouped = pixels.reshaped(group_, cells_).colwise().mean().transpose();
    return grouped;
  }
  // A block of group_y_ rows by group_x_ cells per filter cell.
  const Eigen::Index nx = model_.columns(), ny = model_.rows();
  const Eigen::Index plant_nx = nx * group_x_;
  Eigen::VectorXd filter = Eigen::VectorXd::Zero(cells_);
  for (Eigen::Index i = 0; i < ny * group_y_; ++i) {
    for (Eigen::Index j = 0; j < plant_nx; ++j) {
      filter[(i / group_y_) * nx + j / group_x_] += pixels[i * plant_nx + j];
    }
  }
  grouped = filter / group_;
  return grouped;
}

Eigen::VectorXd DekfEstimator::ToPlantCells(const Eigen::VectorXd& filter) const {
  const Eigen::VectorXd& centres = model_.cell_centres();
  if (plant_rows_.size() == 1) return Resample(centres, filter, plant_centres_);
  // Bilinear: along x within each filter row, then across for each plant column.
  const Eigen::Index nx = model_.columns(), ny = model_.rows();
  const Eigen::Index plant_nx = plant_centres_.size(), plant_ny = plant_rows_.size();
  Eigen::MatrixXd along(ny, plant_nx);
  for (Eigen::Index i = 0; i < ny; ++i) {
    along.row(i) = Resample(centres, filter.segment(i * nx, nx), plant_centres_).transpose();
  }
  Eigen::VectorXd plant(plant_nx * plant_ny);
  for (Eigen::Index j = 0; j < plant_nx; ++j) {
    const Eigen::VectorXd column = Resample(model_.row_centres(), along.col(j), plant_rows_);
    for (Eigen::Index i = 0; i < plant_ny; ++i) plant[i * plant_nx + j] = column[i];
  }
  return plant;
}

void DekfEstimator::PublishEstimate(DekfState& state,
                                    const GridFusionIterate* previous_fusion) const {
  FillEstimate(state, previous_fusion, model_, config_.absorption_variation_weight);
  if (group_ == 1) return;  // the filter's cells are the plant's
  signals::Estimate& e = state.estimate;
  e.monomer = ToPlantCells(e.monomer);
  e.absorption = ToPlantCells(e.absorption);
  e.monomer_std = ToPlantCells(e.monomer_std);
  e.absorption_std = ToPlantCells(e.absorption_std);
}

DekfState DekfEstimator::Initial(const signals::Measurement& first_frame) const {
  Eigen::VectorXd grouped;
  const Eigen::VectorXd& pixels = FilterPixels(first_frame.temperature, grouped);
  // The film starts at one temperature up to `initial_temperature_spread`: each cell's prior is
  // the frame's mean over the panel, which the cell's own pixel then updates.
  const double r = PixelVariance();
  const double prior_variance =
      config_.initial_temperature_spread * config_.initial_temperature_spread + r / cells_;
  const double mean_temperature = pixels.mean();
  const double t_variance = prior_variance * r / (prior_variance + r);
  const Eigen::VectorXd temperature =
      (pixels.array() * prior_variance + mean_temperature * r) / (prior_variance + r);
  DekfState state;
  state.cells.resize(cells_);
  for (Eigen::Index j = 0; j < cells_; ++j) {
    DekfCell& cell = state.cells[j];
    cell.state = CellState(1.0, 0.0, temperature[j]);
    cell.covariance(kTemperature, kTemperature) = t_variance;
    cell.absorption_variance = config_.absorption_initial_std * config_.absorption_initial_std;
  }
  state.frame_time_s = first_frame.time_s;
  state.source_position_m = first_frame.source_position_m;
  state.source_position_y_m = first_frame.source_position_y_m;
  MarkPassed(model_, first_frame.source_position_m, first_frame.source_position_m,
             first_frame.source_position_y_m, true, state.passed);
  state.panel[kThermalGain] = model_.thermal_gain();
  const double gain_std = config_.thermal_gain_initial_std * model_.thermal_gain();
  state.panel_covariance(kThermalGain, kThermalGain) = gain_std * gain_std;
  state.panel_covariance(kAbsorptionOffset, kAbsorptionOffset) =
      config_.absorption_common_std * config_.absorption_common_std;
  if (config_.absorption_common_std > 0.0) {
    for (DekfCell& cell : state.cells) cell.panel_sensitivity(3, kAbsorptionOffset) = 1.0;
  }
  PublishEstimate(state, nullptr);
  return state;
}

DekfState DekfEstimator::Update(const DekfState& prior, const signals::Measurement& frame) const {
  if (prior.cells.size() != static_cast<std::size_t>(cells_)) {
    throw std::logic_error("dekf: state of the wrong size");
  }
  Eigen::VectorXd grouped;
  const Eigen::VectorXd& pixels = FilterPixels(frame.temperature, grouped);
  const Interval interval =
      PrepareInterval(model_, config_, model_step_s_, PixelVariance(), prior, frame);
  DekfState post;
  post.panel = prior.panel;
  post.panel_covariance = prior.panel_covariance;
  const bool panel = post.panel_covariance.diagonal().maxCoeff() > 0.0;
  std::vector<PanelEvidence> evidence(panel ? cells_ : 0);
  // Each cell appended as its steps make it, rather than all made (zeroed) first.
  post.cells.reserve(cells_);
  // Step 1 by blocks of cells, their predictions on the stack; the thermal gain's sensitivity
  // only when theta is estimated (it feeds phi- alone).
  constexpr Eigen::Index kBlock = 32;
  std::array<CellState, kBlock> x;
  std::array<double, kBlock> eta;
  std::array<CellPrediction, kBlock> predictions;
  std::array<Prior, kBlock> priors;
  for (Eigen::Index start = 0; start < cells_; start += kBlock) {
    const Eigen::Index n = std::min<Eigen::Index>(kBlock, cells_ - start);
    for (Eigen::Index j = 0; j < n; ++j) {
      x[j] = prior.cells[start + j].state;
      eta[j] = prior.cells[start + j].absorption;
    }
    const auto size = static_cast<std::size_t>(n);
    model_.PredictCells({x.data(), size}, {eta.data(), size},
                        {interval.unit_flux.middleRows(start, n), interval.substep_s,
                         interval.conduction_k.segment(start, n)},
                        prior.panel[kThermalGain], panel, {predictions.data(), size});
    // Steps 1-2 of the block's cells, then their corrections: each cell's steps are a chain of
    // divisions and products, and in two loops the cells' chains overlap (one loop's body was
    // too long for the processor to start the next cell while one waited).
    for (Eigen::Index j = 0; j < n; ++j) {
      priors[j] = PrepareCell(interval, start + j, predictions[j], prior.cells[start + j], panel);
    }
    for (Eigen::Index j = start; j < start + n; ++j) {
      const PanelEvidence e = CorrectCell(config_, interval, j, priors[j - start], prior.cells[j],
                                          pixels[j], panel, post.cells);
      if (panel) evidence[j] = e;
    }
  }
  if (panel) CorrectPanel(evidence, config_, post);
  post.frame_time_s = frame.time_s;
  post.source_position_m = frame.source_position_m;
  post.source_position_y_m = frame.source_position_y_m;
  post.passed = prior.passed;
  MarkPassed(model_, prior.source_position_m, frame.source_position_m, frame.source_position_y_m,
             false, post.passed);
  PublishEstimate(post, &prior.fusion);
  return post;
}

Eigen::Matrix3d DekfCell::TotalCovariance() const {
  return covariance + sensitivity * sensitivity.transpose() * absorption_variance;
}

bool DekfCell::AllFinite() const {
  return state.allFinite() && std::isfinite(absorption) && sensitivity.allFinite() &&
         covariance.allFinite() && std::isfinite(absorption_variance) &&
         panel_sensitivity.allFinite();
}

bool DekfState::AllFinite() const {
  return std::isfinite(frame_time_s) && std::isfinite(source_position_m) &&
         std::isfinite(source_position_y_m) && panel.allFinite() && panel_covariance.allFinite() &&
         std::all_of(cells.begin(), cells.end(), [](const DekfCell& c) { return c.AllFinite(); });
}

}  // namespace curesim::estimation
