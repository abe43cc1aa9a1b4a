#pragma once
// The physics the truth plant, the DEKF's reduced model and the MPC's share (model.md section 1,
// paper Eqs. 1-6 with the corrected Eq. 1). Each takes its parameters as arguments, never a plant
// object, so that the estimator and the controller can be given their own (possibly wrong) model.
//
//   E_ph  = N_A h c / lambda_uv                                  [J/einstein]
//   I     = phi d0^2 / (pi ((x_a - x)^2 + d0^2)^2)               [W/m^2], unit absorption (Eq. 1)
//   kappa = -(k_p / sqrt(k_t)) sqrt(phi_q eps P0)                [1/s per sqrt(einstein/(m^2 s))]
//   a     = phi_q eps / 2, 0 without bleaching                   [m^2/einstein]       (Eqs. 2, 5)
//
// Exposure over a step dt of constant photon flux I_p, from the dose D at its start: the integral
// of sqrt(I_p) exp(-a D(t)) with D(t) = D + I_p t, in closed form,
//
//   E = sqrt(I_p) exp(-a D) dt F(y),   y = a I_p dt,   F(y) = (1 - exp(-y)) / y,
//
// so that ln m grows by kappa E over the step, exactly (unconditionally stable).
//
// Conduction by FTCS on cells with mirror ghost cells (insulated ends, dT/dx = 0):
//   L_j = T_(j-1) - 2 T_j + T_(j+1),   T_(-1) = T_0,  T_N = T_(N-1).

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "curesim/config/scenario.hpp"

namespace curesim::plant {

// Positions this close count as the same: the source arrived at x_end, stands at x_start or at a
// plan node (round-off of the position integral).
inline constexpr double kArrivalTolerance_m = 1e-9;

// Photon energy of one einstein at `wavelength_m`: N_A h c / lambda [J/mol].
double PhotonEnergyPerMole(double wavelength_m);

// Composite kinetic factor kappa of Eq. 4 (negative).
double KineticFactor(const config::MaterialConfig& material);

// The thermal gain G = dH M_init / rho_c [K]: the temperature rise of the film per unit of
// conversion, without losses; what ties the camera's heat to the cure.
inline double ThermalGain(const config::MaterialConfig& material) {
  return material.enthalpy * material.monomer_initial / material.heat_capacity;
}

// a = phi_q eps / 2, the rate at which the dose bleaches the photoinitiator; 0 without bleaching.
double BleachRate(const config::MaterialConfig& material);

// Eq. 1 (corrected) for one source of radiant power phi at height d0, point by point: the
// irradiance I = scale / (s2 + d0^2)^2 with scale = phi d0^2 / pi, at a point whose squared
// in-plane distance from the source's foot is s2, and the photon flux eta I / E_ph there. The
// vector forms below, the plant and the estimator all evaluate Eq. 1 through it, so that they give
// the same numbers operation for operation.
class LambertianSource {
 public:
  LambertianSource(double power_w, double distance_m)
      : d2_(distance_m * distance_m), scale_(power_w * d2_ / std::numbers::pi) {}
  // [W/m^2], unit absorption.
  double Irradiance(double s2) const {
    const double r2 = s2 + d2_;
    return scale_ / (r2 * r2);
  }
  // [einstein/(m^2 s)] for absorption `eta` and photon energy `photon_energy` [J/einstein].
  double PhotonFlux(double eta, double s2, double photon_energy) const {
    return (eta * Irradiance(s2)) / photon_energy;
  }

 private:
  double d2_;
  double scale_;
};

// Lambertian irradiance of Eq. 1 (corrected) at the points `x`, for unit absorption [W/m^2].
Eigen::VectorXd LambertianIrradiance(const Eigen::VectorXd& x, double source_position,
                                     double power_w, double distance_m);

// The same over a panel (x_j, y_i), row by row (grid.hpp): I = phi d0^2 / (pi ((x_a - x)^2 +
// (y_a - y)^2 + d0^2)^2), whose integral over the plane is phi. On the row y_i = y_a it equals
// LambertianIrradiance bit for bit.
Eigen::VectorXd LambertianIrradiance(const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                                     double source_x, double source_y, double power_w,
                                     double distance_m);

// Photon flux I_p = eta I / E_ph [einstein/(m^2 s)] on the cells `x` of absorption `eta`, from a
// source at `source_position` of radiant power `power_w` (E_ph = `photon_energy`, J/einstein).
Eigen::VectorXd PhotonFlux(const Eigen::VectorXd& eta, const Eigen::VectorXd& x,
                           double source_position, double power_w, double distance_m,
                           double photon_energy);
// The same over a panel's cells (x_j, y_i), row by row, from a source at (source_x, source_y).
Eigen::VectorXd PhotonFlux(const Eigen::VectorXd& eta, const Eigen::VectorXd& x,
                           const Eigen::VectorXd& y, double source_x, double source_y,
                           double power_w, double distance_m, double photon_energy);

// F(y) = (1 - exp(-y)) / y, accurate for small y.
inline double OneMinusExpOverY(double y) {
  if (std::abs(y) < 1e-8) return 1.0 - 0.5 * y;
  return -std::expm1(-y) / y;
}

// The exposure E over one step and the factors it is made of, which the DEKF's Jacobians reuse.
struct StepExposure {
  double unbleached = 0.0;     // sqrt(I_p) exp(-a D) dt
  double bleach_y = 0.0;       // y = a I_p dt
  double bleach_factor = 1.0;  // F(y)
  double exposure = 0.0;       // E = unbleached F(y)
};

// E over a step of `dt_s` at photon flux `photon_flux` [einstein/(m^2 s)] from `dose`
// [einstein/m^2], with bleach rate `bleach_rate` (a).
inline StepExposure ExposureOverStep(double photon_flux, double dose, double bleach_rate,
                                     double dt_s) {
  StepExposure e;
  e.bleach_y = bleach_rate * photon_flux * dt_s;
  e.bleach_factor = OneMinusExpOverY(e.bleach_y);
  e.unbleached = std::sqrt(photon_flux) * std::exp(-bleach_rate * dose) * dt_s;
  e.exposure = e.unbleached * e.bleach_factor;
  return e;
}

// A cell's monomer m and dose D after one step of `dt_s` at constant photon flux: m exp(kappa E)
// (E by ExposureOverStep) and D + I_p dt. The truth plant's kinetics, shared with the models
// that must reproduce it exactly (the oracle's schedule model, which also keeps the factors).
struct CellCure {
  double monomer = 1.0;
  double dose = 0.0;
  StepExposure exposure;  // E and its factors
  double growth = 1.0;    // exp(kappa E) = m' / m
};
inline CellCure CureOverStep(double monomer, double dose, double photon_flux, double kappa,
                             double bleach_rate, double dt_s) {
  CellCure out;
  out.exposure = ExposureOverStep(photon_flux, dose, bleach_rate, dt_s);
  out.growth = std::exp(kappa * out.exposure.exposure);
  out.monomer = monomer * out.growth;
  out.dose = dose + photon_flux * dt_s;
  return out;
}

// L_j of the field `t`, with mirror ghost cells at both ends.
inline double MirrorLaplacian(const Eigen::VectorXd& t, Eigen::Index j) {
  const Eigen::Index n = t.size();
  const double left = t[j > 0 ? j - 1 : 0];
  const double right = t[j + 1 < n ? j + 1 : n - 1];
  return left - 2.0 * t[j] + right;
}

}  // namespace curesim::plant
