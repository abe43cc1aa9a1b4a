#pragma once
// `estimator.type: dekf`: a dual extended Kalman filter (Wan & Nelson's structure, with the
// two-stage coupling of Friedland's separate-bias filter) on the IR camera frames, one small filter
// pair per cell (docs/estimator.md). Per cell j and camera interval k-1 -> k:
//
//   1. predict (x = (m, D, T), given eta):              (dekf_cell_model.hpp)
//        x-   = f(x, eta),   S- = A S A^T + Q,   Q = diag(q_m^2, 0, q_T^2) dt
//        psi- = A psi + b    (sensitivity dx/deta, carried recursively)
//   2. freeze: where the cell's unit-absorption irradiance over the interval is below
//      `freeze_irradiance` of the full-power peak, eta is frozen (no random walk, K_eta = 0);
//      elsewhere eta walks: eta- = eta,  P- = P + q_eta^2 dt
//   3. correct the state filter given eta, H = [0 0 1], r = sigma_cam^2:
//        e = y - T-,   s_x = S-_TT + r,   K = S- H^T / s_x
//        S = (I - K H) S- (I - K H)^T + K r K^T,   psi = (I - K H) psi-
//   4. correct eta through the sensitivity (active cells):
//        C = H psi-,  s = s_x + C^2 P-,  K_eta = P- C / s,  eta = eta- + K_eta e,  P = P- s_x / s
//   5. couple: x = x- + K e + psi (eta - eta-)
//   6. publish the estimate (below).
//
// S is the state covariance given eta; the state's total covariance is S + psi P psi^T, and the
// cross-covariance is psi P, so on the linearised model the pair equals the joint EKF over
// (m, D, T, eta).
// Initial: m = 1, D = 0, T = the first frame's pixel fused with the frame's mean (prior variance
// initial_temperature_spread^2 + r/N), S = diag(0, 0, that posterior variance), psi = 0, eta = 1,
// P = absorption_initial_std^2. eta is kept in [absorption_min, absorption_max], m in [0, 1].
//
// Two parameters of the whole panel, theta = (G, c), are estimated jointly with the cells:
//   G, the thermal gain dH M_init / rho_c [K] (`thermal_gain_initial_std` > 0; otherwise the
//     model's, known), which turns the camera's heat into cure;
//   c, the panel's common absorption offset (`absorption_common_std` > 0): every cell's eta starts
//     as 1 + c + d_j, c shared, d_j its own (std absorption_initial_std), so that cells learnt
//     move the prior of the cells not yet seen, and a panel that absorbs less or more all over is
//     not read as a wrong G.
// Given theta the cells are independent (each cell's model and pixel involve theta and the cell
// alone), so the joint EKF over (theta, every cell) keeps the form "cell | theta" for all cells:
// each cell carries its sensitivity Phi = d(x, eta)/dtheta (4 x 2; Friedland's two-stage filter
// once more, theta the bias), and theta's own filter takes every cell's innovation. Per frame:
//   1'. Phi-_x = A Phi_x + b Phi_eta + g e_G^T,  Phi-_eta = Phi_eta   (g = df/dG, cell model's)
//   3'. Phi = Phi- - K4 Phi-_T, with K4 the cell's joint gain on (x, eta): (K + psi K_eta, K_eta)
//   4'. theta's update from every cell's innovation e_j, which given theta has mean
//       C_j (theta - theta-) and variance s_j (the cell's joint innovation variance), C_j = Phi-_T:
//         L = sum_j C_j C_j^T / s_j,  P_theta = P- (I + L P-)^-1,
//         theta = theta- + P_theta sum_j C_j e_j / s_j
//       (the information form, written so that a parameter of variance 0 stays where it is);
//   5'. every cell follows along its sensitivity: (x, eta) += Phi (theta - theta-).
// The cells' covariances are given theta; the estimate's std adds Phi_m P_theta Phi_m^T. theta
// starts at (the model's G, 0) with variances ((thermal_gain_initial_std G)^2,
// absorption_common_std^2), Phi_eta = (0, 1), and does not walk (both are constants).
//
// `Estimate` is the filters' view for the controller: the eta of the cells the source has passed is
// fused across neighbours (absorption_fusion.hpp), and m follows along psi_m; the filters
// themselves keep their own per-cell estimates. On a strip the cells passed are those with
// centre x_j <= x_a. On a panel a cell is passed once the source, on a pass within reach across
// (|y_i - y_a| <= d0, the source's height: the cell's irradiance at least a quarter of the
// row's under the source), has been at or beyond the cell's x in the direction it moves (at the
// first frame, the first pass's, +x); once passed it stays passed. With one row under the
// source's one forward pass the two rules are the same. The panel's fusion is total variation on
// the 4-neighbour grid graph among the passed cells (FuseAbsorptionOnGrid), started from the
// previous frame's iterate.
//
// The filter runs on its own cells: the plant's in groups of round(cell_size / dx) along x (and
// round(cell_size / dy) across on a panel; 1 at the default 1 cm grid), each measured by its
// pixels' mean (noise variance r / group); `Estimate` is interpolated linearly (bilinearly on a
// panel) to the plant's cells. Below ~1 cm the cells' eta is barely identifiable from their own
// pixels, conduction spreading a cell's heat over several within a frame (docs/estimator.md
// section 2.1).

#include <Eigen/Dense>
#include <vector>

#include "curesim/config/scenario.hpp"
#include "curesim/estimation/absorption_fusion.hpp"
#include "curesim/estimation/dekf_cell_model.hpp"
#include "curesim/signals/estimate.hpp"
#include "curesim/signals/measurement.hpp"

namespace curesim::estimation {

// One filter cell's pair of filters after a frame.
struct DekfCell {
  CellState state = CellState::Zero();                    // x = (m, D, T)
  double absorption = 1.0;                                // eta
  Eigen::Vector3d sensitivity = Eigen::Vector3d::Zero();  // psi = dx/deta
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();   // S, given eta
  double absorption_variance = 0.0;                       // P
  // Phi = d(m, D, T, eta)/d(G, c), the cell's sensitivity to the panel's parameters.
  Eigen::Matrix<double, 4, 2> panel_sensitivity = Eigen::Matrix<double, 4, 2>::Zero();

  // S + psi P psi^T: the state's covariance including the uncertainty of eta.
  Eigen::Matrix3d TotalCovariance() const;
  bool AllFinite() const;
};

// The filter's memory between frames and its estimate at the plant's cells.
struct DekfState {
  signals::Estimate estimate;                                  // at the plant's cells
  std::vector<DekfCell> cells;                                 // at the filter's cells
  double frame_time_s = 0.0;                                   // t_k of the last frame
  double source_position_m = 0.0;                              // x_a(t_k)
  double source_position_y_m = 0.0;                            // y_a(t_k)
  Eigen::Vector2d panel = Eigen::Vector2d::Zero();             // theta = (G [K], c [-])
  Eigen::Matrix2d panel_covariance = Eigen::Matrix2d::Zero();  // P_theta; 0 where known
  std::vector<bool> passed;  // per filter cell: the source has passed it (the fusion's cells)
  // On a panel: the fusion's last iterate, where the next frame's starts, and how it ended.
  GridFusionIterate fusion;
  GridFusionStatus fusion_status = GridFusionStatus::kExact;
  int fusion_iterations = 0;

  bool AllFinite() const;
};

class DekfEstimator {
 public:
  explicit DekfEstimator(const config::Scenario& scenario);

  DekfState Initial(const signals::Measurement& first_frame) const;
  DekfState Update(const DekfState& state, const signals::Measurement& frame) const;

  // The filter's own cells (`estimator.dekf.cell_size`), whose state DekfState carries.
  const DekfCellModel& model() const { return model_; }

 private:
  // The frame averaged over each filter cell's group of pixels, into `grouped`; the frame itself
  // (not copied) when each filter cell is one pixel.
  const Eigen::VectorXd& FilterPixels(const Eigen::VectorXd& pixels,
                                      Eigen::VectorXd& grouped) const;
  // A per-filter-cell field at the plant's cells (linear between the filter's centres, constant
  // beyond the end ones), filter cells of more than one plant cell.
  Eigen::VectorXd ToPlantCells(const Eigen::VectorXd& filter) const;
  // Step 6: fills state.estimate (at the plant's cells) from the filter cells, and on a panel
  // state.fusion, the fusion started from `previous_fusion` (the prior frame's; none at the first).
  void PublishEstimate(DekfState& state, const GridFusionIterate* previous_fusion) const;
  // Noise variance of a filter cell's averaged pixel.
  double PixelVariance() const {
    return config_.measurement_noise_std * config_.measurement_noise_std / group_;
  }

  DekfCellModel model_;
  config::DekfConfig config_;
  double model_step_s_;  // substep of the reduced model (the scenario's plant step)
  int cells_;            // the filter's
  int group_x_;          // plant cells per filter cell along x
  int group_y_;          // and across (1 on a strip)
  int group_;            // plant cells per filter cell, group_x_ group_y_
  Eigen::VectorXd plant_centres_;
  Eigen::VectorXd plant_rows_;  // the plant's row centres
};

}  // namespace curesim::estimation
