// The truth plant: irradiance, kinetics with bleaching and the FTCS heat equation (see the header).
#include "curesim/plant/curing_plant.hpp"

#include <algorithm>
#include <cmath>

namespace curesim::plant {

CuringPlant::CuringPlant(const config::Scenario& s)
    : x_(CellCentres(s.target.length, s.target.cells)),
      y_(RowCentres(s.target)),
      eta_(EvaluateAbsorption(s.target.absorption, x_, y_)),
      dx_(s.target.length / s.target.cells),
      dy_(s.target.width / s.target.cells_across),
      path_(s),
      distance_(s.source.distance),
      photon_energy_(PhotonEnergyPerMole(s.source.wavelength)),
      kappa_(KineticFactor(s.material)),
      bleach_rate_(BleachRate(s.material)),
      monomer_initial_(s.material.monomer_initial),
      enthalpy_(s.material.enthalpy),
      rho_c_(s.material.heat_capacity),
      conductivity_(s.material.conductivity),
      heat_loss_(s.material.heat_loss),
      ambient_(s.material.ambient_temperature),
      initial_temperature_(s.material.initial_temperature),
      thermal_gain_(ThermalGain(s.material)) {}

PlantState CuringPlant::Initial() const {
  PlantState s;
  s.source_position_m = path_.StartX();
  s.path = path_.Start();
  s.monomer = Eigen::VectorXd::Ones(eta_.size());
  s.dose = Eigen::VectorXd::Zero(eta_.size());
  s.temperature = Eigen::VectorXd::Constant(eta_.size(), initial_temperature_);
  return s;
}

PlantState CuringPlant::Step(const PlantState& state, const signals::ActuatorInput& input,
                             double dt_s) const {
  const Eigen::Index n = eta_.size();
  const Eigen::Index nx = x_.size();
  const Eigen::Index ny = y_.size();
  PlantState next = state;
  next.time_s = state.time_s + dt_s;
  path_.Advance(next.source_position_m, next.path, input.velocity_mps, input.power_w, dt_s);
  next.energy_j = state.energy_j + input.power_w * dt_s;

  // Kinetics, exact for the irradiance at the step's mid position.
  const PathPoint mid =
      path_.Midway(state.source_position_m, state.path, input.velocity_mps, input.power_w, dt_s);
  Eigen::VectorXd heat_release(n);  // J/m^3 released over the step
  if (input.power_w > 0.0) {
    const Eigen::VectorXd photon_flux =
        PhotonFlux(eta_, x_, y_, mid.x_m, mid.y_m, input.power_w, distance_, photon_energy_);
    for (Eigen::Index j = 0; j < n; ++j) {
      const CellCure cure =
          CureOverStep(state.monomer[j], state.dose[j], photon_flux[j], kappa_, bleach_rate_, dt_s);
      next.monomer[j] = cure.monomer;
      next.dose[j] = cure.dose;
      heat_release[j] = enthalpy_ * monomer_initial_ * (state.monomer[j] - next.monomer[j]);
    }
  } else {
    heat_release.setZero();
  }

  // FTCS with mirror ghost cells (insulated edges): along each row, and across the rows on a
  // panel (the 5-point stencil); a strip has no conduction across.
  const double diffusion = conductivity_ * dt_s / (rho_c_ * dx_ * dx_);
  const double diffusion_across = conductivity_ * dt_s / (rho_c_ * dy_ * dy_);
  const double loss = heat_loss_ * dt_s / rho_c_;
  const Eigen::VectorXd& t = state.temperature;
  double lost = 0.0;
  for (Eigen::Index i = 0; i < ny; ++i) {
    const Eigen::Index row = i * nx;
    const Eigen::Index below = i > 0 ? row - nx : row;
    const Eigen::Index above = i + 1 < ny ? row + nx : row;
    for (Eigen::Index j = 0; j < nx; ++j) {
      const Eigen::Index c = row + j;
      const double excess = t[c] - ambient_;
      const double left = t[j > 0 ? c - 1 : c];
      const double right = t[j + 1 < nx ? c + 1 : c];
      double change = diffusion * (left - 2.0 * t[c] + right);
      if (ny > 1) change += diffusion_across * (t[below + j] - 2.0 * t[c] + t[above + j]);
      next.temperature[c] = t[c] + change - loss * excess + heat_release[c] / rho_c_;
      lost += heat_loss_ * excess;
    }
  }
  const double cell_area = ny > 1 ? dx_ * dy_ : dx_;
  next.heat_lost_j_per_m2 = state.heat_lost_j_per_m2 + lost * cell_area * dt_s;
  return next;
}

Eigen::VectorXd CuringPlant::Cure(const PlantState& state) const {
  return (1.0 - state.monomer.array()).matrix();
}

}  // namespace curesim::plant
