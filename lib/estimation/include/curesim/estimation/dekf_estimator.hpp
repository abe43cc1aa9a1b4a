#pragma once
// `estimator.type: dekf`: a dual extended Kalman filter (Wan & Nelson's structure, with the
// two-stage coupling of Friedland's separate-bias filter) on the IR camera frames, one small filter
// pair per cell (docs/estimator.md). Per cell j and camera interval k-1 -> k:
//
//   state filter (x = (m, D, T), given eta):            parameter filter (eta, random walk):
//     x-   = f(x, eta)                 (dekf_cell_model.hpp)     eta- = eta,  P- = P + q_eta^2 dt
//     S-   = A S A^T + Q,  Q = diag(q_m^2, 0, q_T^2) dt
//     psi- = A psi + b     (sensitivity dx/deta, carried recursively)
//     e    = y - T-,   s_x = S-_TT + r,   K = S- H^T / s_x,   H = [0 0 1],   r = sigma_cam^2
//     S    = (I - K H) S- (I - K H)^T + K r K^T            C = H psi-,  s = s_x + C^2 P-
//     psi  = (I - K H) psi-                                   K_eta = P- C / s
//     x    = x- + K e + psi (eta - eta-)                      eta = eta- + K_eta e,  P = P- s_x / s
//
// S is the state covariance given eta; the state's total covariance is S + psi P psi^T, and the
// cross-covariance is psi P, so on the linearised model the pair equals the joint EKF over
// (m, D, T, eta). Where the cell's unit-absorption irradiance over the interval is below
// `freeze_irradiance` of the full-power peak, eta is frozen: no random walk, K_eta = 0.
// Initial: m = 1, D = 0, T = the first frame's pixel fused with the frame's mean (prior variance
// initial_temperature_spread^2 + r/N), S = diag(0, 0, that posterior variance), psi = 0, eta = 1,
// P = absorption_initial_std^2. eta is kept in [absorption_min, absorption_max], m in [0, 1].
//
// `Estimate` is the filters' view for the controller: the eta of the cells the source has passed is
// fused across neighbours (absorption_fusion.hpp), and m follows along psi_m; the filters
// themselves keep their own per-cell estimates.
//
// The filter runs on its own cells: the plant's in groups of round(cell_size / dx) (1 at the
// default 1 cm grid), each measured by its pixels' mean (noise variance r / group); `Estimate` is
// interpolated linearly to the plant's cells. Below ~1 cm the cells' eta is barely identifiable
// from their own pixels, conduction spreading a cell's heat over several within a frame
// (docs/estimator.md section 2.1).
//
// The filter is immutable; its memory DekfState carries, with N filter cells,
//   filter_state = [m (N), D (N), T (N), eta (N), psi_m (N), psi_D (N), psi_T (N), t_k, x_a(t_k)]
//   covariance   = N x 7, row j = (S_mm, S_mD, S_mT, S_DD, S_DT, S_TT, P_eta) of cell j.
// The accessors below read them back.

#include <Eigen/Dense>

#include "curesim/config/scenario.hpp"
#include "curesim/estimation/dekf_cell_model.hpp"
#include "curesim/signals/estimate.hpp"
#include "curesim/signals/measurement.hpp"

namespace curesim::estimation {

// The filter's memory between frames (layout above) and its estimate at the plant's cells.
struct DekfState {
  signals::Estimate estimate;
  Eigen::VectorXd filter_state;
  Eigen::MatrixXd covariance;
};

class DekfEstimator {
 public:
  explicit DekfEstimator(const config::Scenario& scenario);

  DekfState Initial(const signals::Measurement& first_frame) const;
  DekfState Update(const DekfState& state, const signals::Measurement& frame) const;

  // The filter's own cells (`estimator.dekf.cell_size`), whose state DekfState carries.
  const DekfCellModel& model() const { return model_; }

 private:
  // The frame averaged over each filter cell's group of pixels.
  Eigen::VectorXd FilterPixels(const Eigen::VectorXd& pixels) const;
  // A per-filter-cell field at the plant's cells (linear between the filter's centres, constant
  // beyond the end ones).
  Eigen::VectorXd ToPlantCells(const Eigen::VectorXd& filter) const;
  // Fills state.estimate (at the plant's cells) from the filter state.
  void PublishEstimate(DekfState& state) const;
  // Noise variance of a filter cell's averaged pixel.
  double PixelVariance() const {
    return config_.measurement_noise_std * config_.measurement_noise_std / group_;
  }

  DekfCellModel model_;
  config::DekfConfig config_;
  double model_step_s_;  // substep of the reduced model (the scenario's plant step)
  int cells_;            // the filter's
  int group_;            // plant cells per filter cell
  Eigen::VectorXd plant_centres_;
};

// Readers of a DekfState (layout above).
struct DekfCell {
  CellState state;              // (m, D, T)
  double absorption = 1.0;      // eta
  Eigen::Vector3d sensitivity;  // psi = dx/deta
  Eigen::Matrix3d covariance;   // S, given eta
  double absorption_variance = 0.0;

  // S + psi P psi^T: the state's covariance including the uncertainty of eta.
  Eigen::Matrix3d TotalCovariance() const;
};
DekfCell ReadDekfCell(const DekfState& state, Eigen::Index cell);

}  // namespace curesim::estimation
