#pragma once
// The truth plant: the full nonlinear UV-curing model of model.md section 1 (paper Eqs. 1-6, with
// the corrected Eq. 1). Only the simulation uses it; estimators and controllers build their own
// reduced models from configuration, with the physics they share in physics.hpp.
//
//   I_j   = eta_j phi d0^2 / (pi ((x_a - x_j)^2 + d0^2)^2)      [W/m^2]         (Eq. 1, corrected)
//           on a panel with cells across, (x_a - x_j)^2 + (y_a - y_i)^2 in place of (x_a - x_j)^2
//   I_p   = I / E_ph,   E_ph = N_A h c / lambda_uv               [einstein/(m^2 s)]
//   dD/dt = I_p                                                  [einstein/m^2]
//   dm/dt = kappa m exp(-a D) sqrt(I_p),  m = M/M_init,  a = phi_q eps / 2        (Eqs. 2, 5)
//   kappa = -(k_p / sqrt(k_t)) sqrt(phi_q eps P0)                [1/s per sqrt(einstein/(m^2 s))]
//   rho_c dT/dt = lambda d2T/dx2 + dH M_init (-dm/dt) - h (T - T_inf),  dT/dx = 0 at the ends
//                                                                                 (Eqs. 3, 6)
//           on a panel with cells across, lambda (d2T/dx2 + d2T/dy2), insulated on every edge
//
// Integration over one plant step dt, with the source at the step's mid position:
//   * I_p is constant over the step, so D and ln m are integrated exactly (ExposureOverStep):
//       D(dt) = D0 + I_p dt,
//       ln m(dt) = ln m0 + kappa sqrt(I_p) exp(-a D0) (1 - exp(-a I_p dt)) / (a I_p)
//     (unconditionally stable, exact for a stationary source);
//   * T by FTCS with mirror ghost cells (MirrorLaplacian; the 5-point stencil across rows), the
//     reaction heat being dH M_init (m0 - m(dt)) per step, so energy is conserved to round-off:
//     rho_c sum(T - T_inf) dA + losses = dH M_init sum(m0 - m) dA, dA = dx (dx dy with cells
//     across). FTCS is stable when dt (2 lambda / dx^2 [+ 2 lambda / dy^2] + h) / rho_c <= 1
//     (checked by ValidateScenario).
//   * the source moves along the raster path (raster_path.hpp), its irradiance taken at the
//     step's mid position.
//
// Fields are vectors over the cells, row by row (grid.hpp); one cell across is the 1-D strip.

#include <Eigen/Dense>
#include <vector>

#include "curesim/config/scenario.hpp"
#include "curesim/plant/grid.hpp"
#include "curesim/plant/physics.hpp"
#include "curesim/plant/raster_path.hpp"
#include "curesim/signals/actuator_input.hpp"

namespace curesim::plant {

struct PlantState {
  double time_s = 0.0;
  double source_position_m = 0.0;  // x_a
  PathProgress path;               // y_a, arc length, pass
  Eigen::VectorXd monomer;         // M / M_init per cell, starts at 1
  Eigen::VectorXd dose;            // photon dose D per cell [einstein/m^2]
  Eigen::VectorXd temperature;     // K per cell
  double energy_j = 0.0;           // integral of phi dt [J]
  // Integral of sum_j h (T_j - T_inf) dA dt: J/m^2 of cross-section on a strip (dA = dx), J/m of
  // film thickness on a panel with cells across (dA = dx dy).
  double heat_lost_j_per_m2 = 0.0;
};

class CuringPlant {
 public:
  explicit CuringPlant(const config::Scenario& scenario);

  // At rest at x_start, power off, M = M_init, T = initial temperature.
  PlantState Initial() const;

  // Advances by `dt_s` with power and velocity held.
  PlantState Step(const PlantState& state, const signals::ActuatorInput& input, double dt_s) const;
  // The same into `next`, whose fields are all overwritten (`next` must not be `state`): the
  // closed loop steps two states in turn, so its substeps allocate nothing.
  void StepInto(const PlantState& state, const signals::ActuatorInput& input, double dt_s,
                PlantState& next) const;

  // Cure conversion alpha = 1 - M / M_init.
  Eigen::VectorXd Cure(const PlantState& state) const;

  // x_j, the centres along x (N_x of them), and y_i, the rows' (N_y; one for a strip).
  const Eigen::VectorXd& cell_centres() const { return x_; }
  const Eigen::VectorXd& row_centres() const { return y_; }
  const Eigen::VectorXd& absorption() const { return eta_; }
  double cell_width() const { return dx_; }
  const RasterPath& path() const { return path_; }
  double kappa() const { return kappa_; }
  // The truth's thermal gain G = dH M_init / rho_c [K] (physics.hpp).
  double thermal_gain() const { return thermal_gain_; }

 private:
  Eigen::VectorXd x_;
  Eigen::VectorXd y_;
  Eigen::VectorXd eta_;
  double dx_;
  double dy_;
  RasterPath path_;
  double distance_;
  double photon_energy_;
  double kappa_;
  double bleach_rate_;  // a
  double monomer_initial_;
  double enthalpy_;
  double rho_c_;
  double conductivity_;
  double heat_loss_;
  double ambient_;
  double initial_temperature_;
  double thermal_gain_;
};

}  // namespace curesim::plant
