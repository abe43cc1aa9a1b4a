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
  PlantState next;
  StepInto(state, input, dt_s, next);
  return next;
}

void CuringPlant::StepInto(const PlantState& state, const signals::ActuatorInput& input,
                           double dt_s, PlantState& next) const {
  const Eigen::Index n = eta_.size();
  const Eigen::Index nx = x_.size();
  const Eigen::Index ny = y_.size();
  next.time_s = state.time_s + dt_s;
  next.source_position_m = state.source_position_m;
  next.path = state.path;
  path_.Advance(next.source_position_m, next.path, input.velocity_mps, input.power_w, dt_s);
  next.energy_j = state.energy_j + input.power_w * dt_s;
  next.monomer.resize(n);
  next.dose.resize(n);
  next.temperature.resize(n);

  // Kinetics, exact for the irradiance at the step's mid position (the photon flux of each cell
  // by LambertianSource, as PhotonFlux computes it). Until the conduction below adds the rest,
  // next.temperature holds each cell's rise by its reaction heat over the step,
  // dH M_init (m0 - m(dt)) / rho_c (0 with the power off).
  const PathPoint mid =
      path_.Midway(state.source_position_m, state.path, input.velocity_mps, input.power_w, dt_s);
  if (input.power_w > 0.0) {
    const LambertianSource source(input.power_w, distance_);
    for (Eigen::Index i = 0; i < ny; ++i) {
      const double across = (y_[i] - mid.y_m) * (y_[i] - mid.y_m);
      for (Eigen::Index j = 0; j < nx; ++j) {
        const Eigen::Index c = i * nx + j;
        const double along = (x_[j] - mid.x_m) * (x_[j] - mid.x_m);
        const double photon_flux = source.PhotonFlux(eta_[c], along + across, photon_energy_);
        const CellCure cure =
            CureOverStep(state.monomer[c], state.dose[c], photon_flux, kappa_, bleach_rate_, dt_s);
        next.monomer[c] = cure.monomer;
        next.dose[c] = cure.dose;
        next.temperature[c] =
            enthalpy_ * monomer_initial_ * (state.monomer[c] - cure.monomer) / rho_c_;
      }
    }
  } else {
    next.monomer = state.monomer;
    next.dose = state.dose;
    next.temperature.setZero();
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
      next.temperature[c] = t[c] + change - loss * excess + next.temperature[c];
      lost += heat_loss_ * excess;
    }
  }
  const double cell_area = ny > 1 ? dx_ * dy_ : dx_;
  next.heat_lost_j_per_m2 = state.heat_lost_j_per_m2 + lost * cell_area * dt_s;
}

Eigen::VectorXd CuringPlant::Cure(const PlantState& state) const {
  return (1.0 - state.monomer.array()).matrix();
}

}  // namespace curesim::plant
