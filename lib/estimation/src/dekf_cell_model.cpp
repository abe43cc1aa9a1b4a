// The DEKF's per-cell reduced model and its Jacobians (see the header for the equations).
#include "curesim/estimation/dekf_cell_model.hpp"

#include <cmath>
#include <numbers>

#include "curesim/plant/grid.hpp"
#include "curesim/plant/physics.hpp"

namespace curesim::estimation {
DekfCellModel::DekfCellModel(const config::Scenario& s)
    : x_(plant::CellCentres(s.target.length, s.target.cells)),
      y_(plant::RowCentres(s.target)),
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
      diffusion_rate_across_(s.estimator.dekf.conduction && s.target.cells_across > 1
                                 ? s.material.conductivity * s.target.cells_across *
                                       s.target.cells_across /
                                       (s.material.heat_capacity * s.target.width * s.target.width)
                                 : 0.0),
      ambient_k_(s.material.ambient_temperature),
      peak_unit_flux_(s.source.power_max /
                      (std::numbers::pi * s.source.distance * s.source.distance) / photon_energy_) {
}

Eigen::VectorXd DekfCellModel::UnitPhotonFlux(double position_m, double power_w) const {
  return plant::LambertianIrradiance(x_, position_m, power_w, distance_m_) / photon_energy_;
}

Eigen::VectorXd DekfCellModel::UnitPhotonFlux(double x_m, double y_m, double power_w) const {
  return plant::LambertianIrradiance(x_, y_, x_m, y_m, power_w, distance_m_) / photon_energy_;
}

void DekfCellModel::ConductionChange(const Eigen::VectorXd& field, double delta,
                                     double delta_across, Eigen::VectorXd& change) const {
  if (!is_panel()) {
    for (Eigen::Index j = 0; j < field.size(); ++j) {
      change[j] = delta * plant::MirrorLaplacian(field, j);
    }
    return;
  }
  // The plant's stencil and association (curing_plant.cpp), with mirror cells on every edge.
  const Eigen::Index nx = columns(), ny = rows();
  for (Eigen::Index i = 0; i < ny; ++i) {
    const Eigen::Index row = i * nx;
    const Eigen::Index below = i > 0 ? row - nx : row;
    const Eigen::Index above = i + 1 < ny ? row + nx : row;
    for (Eigen::Index j = 0; j < nx; ++j) {
      const Eigen::Index c = row + j;
      const double left = field[j > 0 ? c - 1 : c];
      const double right = field[j + 1 < nx ? c + 1 : c];
      change[c] = delta * (left - 2.0 * field[c] + right) +
                  delta_across * (field[below + j] - 2.0 * field[c] + field[above + j]);
    }
  }
}

Eigen::VectorXd DekfCellModel::ConductionPerSubstep(const Eigen::VectorXd& t, double substep_s,
                                                    int substeps) const {
  const Eigen::Index n = t.size();
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n);  // summed change over the substeps
  const double delta = diffusion_rate_ * substep_s;
  const double delta_across = diffusion_rate_across_ * substep_s;
  if ((delta == 0.0 && delta_across == 0.0) || n == 0) return u;
  Eigen::VectorXd field = t;
  Eigen::VectorXd change(n);
  for (int s = 0; s < substeps; ++s) {
    ConductionChange(field, delta, delta_across, change);
    field += change;
    u += change;
  }
  if (substeps > 1) u /= substeps;
  return u;
}

CellPrediction DekfCellModel::Predict(const CellState& x, double eta, const CellDrive& drive,
                                      double thermal_gain, bool with_gain_sensitivity) const {
  const auto substeps = static_cast<Eigen::Index>(drive.unit_flux.size());
  const Eigen::Map<const Eigen::MatrixXd> unit_flux(drive.unit_flux.data(), 1, substeps);
  const Eigen::VectorXd conduction = Eigen::VectorXd::Constant(1, drive.conduction_k);
  return PredictCells(x.transpose(), Eigen::VectorXd::Constant(1, eta),
                      {unit_flux, drive.substep_s, conduction}, thermal_gain, with_gain_sensitivity)
      .Cell(0);
}

CellPredictions DekfCellModel::PredictCells(const Eigen::MatrixX3d& x0, const Eigen::VectorXd& eta,
                                            const CellsDrive& drive, double thermal_gain,
                                            bool with_gain_sensitivity) const {
  const Eigen::Index n = x0.rows();
  const double c_h = thermal_gain;
  const double h = drive.substep_s;
  const double a = bleach_rate_;
  const double loss = loss_rate_ * h;
  const double dT_dT = 1.0 - loss;

  CellPredictions out;
  out.monomer = x0.col(kMonomer);
  out.dose = x0.col(kDose);
  out.temperature = x0.col(kTemperature);
  // A = I, b = 0, g = 0.
  for (int k = 0; k < 3; ++k) {
    out.jacobian_monomer[k] = Eigen::ArrayXd::Constant(n, k == kMonomer ? 1.0 : 0.0);
    out.jacobian_heat[k] = Eigen::ArrayXd::Constant(n, k == kTemperature ? 1.0 : 0.0);
    out.sensitivity[k] = Eigen::ArrayXd::Zero(n);
  }
  out.gain_monomer = Eigen::ArrayXd::Zero(n);
  out.gain_heat = Eigen::ArrayXd::Zero(n);

  // The substep's factors of each lit cell: the exposure E and its factors, e = exp(kappa E) and
  // e^-y, whose calls of exp and expm1 have a loop of their own.
  Eigen::ArrayXd exposure(n), unbleached(n), bleach_factor(n), bleach_decay(n), growth(n);
  double* m = out.monomer.data();
  double* dose = out.dose.data();
  double* temperature = out.temperature.data();
  std::array<double*, 3> a_m, a_t;
  for (int k = 0; k < 3; ++k) {
    a_m[k] = out.jacobian_monomer[k].data();
    a_t[k] = out.jacobian_heat[k].data();
  }
  double* b_m = out.sensitivity[kMonomer].data();
  double* b_d = out.sensitivity[kDose].data();
  double* b_t = out.sensitivity[kTemperature].data();
  double* g_m = out.gain_monomer.data();
  double* g_t = out.gain_heat.data();
  for (Eigen::Index s = 0; s < drive.unit_flux.cols(); ++s) {
    const auto flux = drive.unit_flux.col(s);
    for (Eigen::Index j = 0; j < n; ++j) {
      if (!(flux[j] > 0.0)) continue;
      const plant::StepExposure step = plant::ExposureOverStep(eta[j] * flux[j], dose[j], a, h);
      exposure[j] = step.exposure;
      unbleached[j] = step.unbleached;
      bleach_factor[j] = step.bleach_factor;
      bleach_decay[j] = std::exp(-step.bleach_y);
      growth[j] = std::exp(kappa_ * step.exposure);
    }
    for (Eigen::Index j = 0; j < n; ++j) {
      const double g = flux[j];
      const double m0 = m[j], t0 = temperature[j];
      // The substep's A_s = [[e, a_md, 0], [0, 1, 0], [a_tm, a_td, dT_dT]] and b_s, multiplied
      // out by rows without the zero terms (A's middle row is (0, 1, 0): a1 below). The sums keep
      // the association of Eigen's 3 x 3 products, a0 + (a1 + a2), so that the results are
      // exactly the dense products' (the golden files hold them to it, bit for bit on the
      // machine that wrote them); the lamp off is e = 1, a_md = a_tm = a_td = 0, b_s = 0.
      double e = 1.0, a_md = 0.0, a_tm = 0.0, a_td = 0.0;
      double bs_m = 0.0, bs_d = 0.0, bs_t = 0.0;
      double m_next = m0;
      const bool lit = g > 0.0;
      if (lit) {
        const double ip = eta[j] * g;
        e = growth[j];
        m_next = m0 * e;
        const double dE_deta = unbleached[j] * (bleach_decay[j] - 0.5 * bleach_factor[j]) / eta[j];
        a_md = -a * kappa_ * exposure[j] * m_next;
        bs_m = kappa_ * m_next * dE_deta;
        bs_d = g * h;
        a_tm = c_h * (1.0 - e);
        a_td = -c_h * a_md;
        bs_t = -c_h * bs_m;
        dose[j] = dose[j] + ip * h;
      }
      temperature[j] = t0 + drive.conduction_k[j] - loss * (t0 - ambient_k_) + c_h * (m0 - m_next);
      m[j] = m_next;
      for (int k = 0; k < 3; ++k) {
        const double a0 = a_m[k][j], a1 = k == kDose ? 1.0 : 0.0, a2 = a_t[k][j];
        a_m[k][j] = lit ? e * a0 + a_md * a1 : a0;
        a_t[k][j] = lit ? a_tm * a0 + (a_td * a1 + dT_dT * a2) : dT_dT * a2;
      }
      const double b0 = b_m[j], b1 = b_d[j], b2 = b_t[j];
      b_m[j] = lit ? (e * b0 + a_md * b1) + bs_m : b0;
      b_d[j] = lit ? b1 + bs_d : b1;
      b_t[j] = lit ? (a_tm * b0 + (a_td * b1 + dT_dT * b2)) + bs_t : dT_dT * b2;
      if (!with_gain_sensitivity) continue;
      const double g0 = g_m[j], g1 = 0.0, g2 = g_t[j];
      g_m[j] = lit ? e * g0 + a_md * g1 : g0;
      g_t[j] = (lit ? a_tm * g0 + (a_td * g1 + dT_dT * g2) : dT_dT * g2) + (m0 - m_next);
    }
  }
  return out;
}

CellPrediction CellPredictions::Cell(Eigen::Index j) const {
  CellPrediction p;
  p.state = CellState(monomer[j], dose[j], temperature[j]);
  for (int k = 0; k < 3; ++k) {
    p.jacobian(kMonomer, k) = jacobian_monomer[k][j];
    p.jacobian(kDose, k) = k == kDose ? 1.0 : 0.0;
    p.jacobian(kTemperature, k) = jacobian_heat[k][j];
    p.sensitivity[k] = sensitivity[k][j];
  }
  p.gain_sensitivity = Eigen::Vector3d(gain_monomer[j], 0.0, gain_heat[j]);
  return p;
}

}  // namespace curesim::estimation
