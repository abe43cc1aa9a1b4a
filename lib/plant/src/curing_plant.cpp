// The truth plant: irradiance, kinetics with bleaching and the FTCS heat equation (see the header).
#include "curesim/plant/curing_plant.hpp"

#include <algorithm>
#include <cmath>

namespace curesim::plant {

CuringPlant::CuringPlant(const config::Scenario& s)
    : x_(CellCentres(s.target.length, s.target.cells)),
      eta_(EvaluateProfile(s.target.absorption, x_)),
      dx_(s.target.length / s.target.cells),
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
      x_start_(s.actuator.x_start),
      thermal_gain_(ThermalGain(s.material)) {}

PlantState CuringPlant::Initial() const {
  PlantState s;
  s.source_position_m = x_start_;
  s.monomer = Eigen::VectorXd::Ones(x_.size());
  s.dose = Eigen::VectorXd::Zero(x_.size());
  s.temperature = Eigen::VectorXd::Constant(x_.size(), initial_temperature_);
  return s;
}

PlantState CuringPlant::Step(const PlantState& state, const signals::ActuatorInput& input,
                             double dt_s) const {
  const Eigen::Index n = x_.size();
  PlantState next = state;
  const SourceMove move = MoveOverStep(state.source_position_m, input.velocity_mps, dt_s);
  next.time_s = state.time_s + dt_s;
  next.source_position_m = move.end_m;
  next.energy_j = state.energy_j + input.power_w * dt_s;

  // Kinetics, exact for the irradiance at the step's mid position.
  Eigen::VectorXd heat_release(n);  // J/m^3 released over the step
  if (input.power_w > 0.0) {
    const Eigen::VectorXd photon_flux =
        PhotonFlux(eta_, x_, move.mid_m, input.power_w, distance_, photon_energy_);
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

  // FTCS with mirror ghost cells (insulated ends).
  const double diffusion = conductivity_ * dt_s / (rho_c_ * dx_ * dx_);
  const double loss = heat_loss_ * dt_s / rho_c_;
  const Eigen::VectorXd& t = state.temperature;
  double lost = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double excess = t[j] - ambient_;
    next.temperature[j] =
        t[j] + diffusion * MirrorLaplacian(t, j) - loss * excess + heat_release[j] / rho_c_;
    lost += heat_loss_ * excess;
  }
  next.heat_lost_j_per_m2 = state.heat_lost_j_per_m2 + lost * dx_ * dt_s;
  return next;
}

Eigen::VectorXd CuringPlant::Cure(const PlantState& state) const {
  return (1.0 - state.monomer.array()).matrix();
}

}  // namespace curesim::plant
