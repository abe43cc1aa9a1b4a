// The DEKF's per-cell reduced model and its Jacobians (see the header for the equations).
#include "curesim/estimation/dekf_cell_model.hpp"

#include <cmath>
#include <numbers>

#include "curesim/plant/grid.hpp"
#include "curesim/plant/physics.hpp"

namespace curesim::estimation {
DekfCellModel::DekfCellModel(const config::Scenario& s)
    : x_(plant::CellCentres(s.target.length, s.target.cells)),
      distance_m_(s.source.distance),
      photon_energy_(plant::PhotonEnergyPerMole(s.source.wavelength)),
      kappa_(plant::KineticFactor(s.material)),
      bleach_rate_(plant::BleachRate(s.material)),
      heating_k_(plant::ThermalGain(s.material)),
      loss_rate_(s.material.heat_loss / s.material.heat_capacity),
      diffusion_rate_(s.estimator.dekf.conduction
                          ? s.material.conductivity * s.target.cells * s.target.cells /
                                (s.material.heat_capacity * s.target.length * s.target.length)
                          : 0.0),
      ambient_k_(s.material.ambient_temperature),
      peak_unit_flux_(s.source.power_max /
                      (std::numbers::pi * s.source.distance * s.source.distance) / photon_energy_) {
}

Eigen::VectorXd DekfCellModel::UnitPhotonFlux(double position_m, double power_w) const {
  return plant::LambertianIrradiance(x_, position_m, power_w, distance_m_) / photon_energy_;
}

Eigen::VectorXd DekfCellModel::ConductionPerSubstep(const Eigen::VectorXd& t, double substep_s,
                                                    int substeps) const {
  const Eigen::Index n = t.size();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n);  // summed change over the substeps
  const double delta = diffusion_rate_ * substep_s;
  if (delta == 0.0 || n == 0) return u;
  Eigen::VectorXd field = t;
  Eigen::VectorXd change(n);
  for (int s = 0; s < substeps; ++s) {
    for (Eigen::Index j = 0; j < n; ++j) change[j] = delta * plant::MirrorLaplacian(field, j);
    field += change;
    u += change;
  }
  if (substeps > 1) u /= substeps;
  return u;
}

CellPrediction DekfCellModel::Predict(const CellState& x0, double eta, const CellDrive& drive,
                                      double thermal_gain) const {
  const double c_h = thermal_gain;
  const double h = drive.substep_s;
  const double a = bleach_rate_;
  const double loss = loss_rate_ * h;
  const double dT_dT = 1.0 - loss;

  CellPrediction out;
  CellState x = x0;
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  Eigen::Vector3d gain = Eigen::Vector3d::Zero();
  for (const double g : drive.unit_flux) {
    const double m = x[kMonomer], dose = x[kDose], t = x[kTemperature];
    Eigen::Matrix3d As = Eigen::Matrix3d::Zero();
    Eigen::Vector3d bs = Eigen::Vector3d::Zero();
    double m_next = m;
    if (g > 0.0) {
      const double ip = eta * g;
      const plant::StepExposure step = plant::ExposureOverStep(ip, dose, a, h);
      const double exposure = step.exposure;
      const double e = std::exp(kappa_ * exposure);
      m_next = m * e;
      const double dE_deta =
          step.unbleached * (std::exp(-step.bleach_y) - 0.5 * step.bleach_factor) / eta;
      As(kMonomer, kMonomer) = e;
      As(kMonomer, kDose) = -a * kappa_ * exposure * m_next;
      bs[kMonomer] = kappa_ * m_next * dE_deta;
      bs[kDose] = g * h;
      As(kTemperature, kMonomer) = c_h * (1.0 - e);
      As(kTemperature, kDose) = -c_h * As(kMonomer, kDose);
      bs[kTemperature] = -c_h * bs[kMonomer];
      x[kDose] = dose + ip * h;
    } else {
      As(kMonomer, kMonomer) = 1.0;
    }
    As(kDose, kDose) = 1.0;
    As(kTemperature, kTemperature) = dT_dT;
    x[kTemperature] = t + drive.conduction_k - loss * (t - ambient_k_) + c_h * (m - m_next);
    x[kMonomer] = m_next;
    A = As * A;
    b = As * b + bs;
    gain = As * gain;
    gain[kTemperature] += m - m_next;
  }
  out.state = x;
  out.jacobian = A;
  out.sensitivity = b;
  out.gain_sensitivity = gain;
  return out;
}

}  // namespace curesim::estimation
