// The DEKF's per-cell reduced model and its Jacobians (see the header for the equations).
#include "curesim/estimation/dekf_cell_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "curesim/estimation/small_argument_exp.hpp"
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
  CellPrediction out;
  PredictCells({&x, 1}, {&eta, 1}, {unit_flux, drive.substep_s, conduction}, thermal_gain,
               with_gain_sensitivity, {&out, 1});
  return out;
}

void DekfCellModel::PredictCells(std::span<const CellState> x0, std::span<const double> eta,
                                 const CellsDrive& drive, double thermal_gain,
                                 bool with_gain_sensitivity, std::span<CellPrediction> out) const {
  const double c_h = thermal_gain;
  const double h = drive.substep_s;
  const double a = bleach_rate_;
  const double loss = loss_rate_ * h;
  const double dT_dT = 1.0 - loss;
  // By chunks of cells small enough for the substep's factors to sit on the stack: the exposure
  // E and its factors, e = exp(kappa E) and e^-y, by the series of small_argument_exp.hpp in
  // vector code across the chunk (y <= 0.01 and |kappa E| < 0.05 per substep at the defaults),
  // the library's exp and expm1 beyond. exp(-a D) is carried across the substeps: D' = D + ip h,
  // so exp(-a D') = exp(-a D) e^-y; each interval starts it afresh from the corrected D. The
  // substep's four calls (exp twice, expm1, exp of kappa E) thus become none.
  constexpr int kChunk = 32;
  using Chunk = Eigen::Array<double, Eigen::Dynamic, 1, 0, kChunk, 1>;
  Chunk bleach_decay, flux, photon_flux, bleach_y, bleach_factor, step_decay, unbleached, exposure,
      growth, exposure_sensitivity;
  for (std::size_t start = 0; start < x0.size(); start += kChunk) {
    const std::size_t end = std::min(start + kChunk, x0.size());
    const auto n = static_cast<Eigen::Index>(end - start);
    bleach_decay.resize(n);
    for (std::size_t j = start; j < end; ++j) {
      out[j].state = x0[j];
      out[j].jacobian.setIdentity();
      out[j].sensitivity.setZero();
      out[j].gain_sensitivity.setZero();
      const bool lit = (drive.unit_flux.row(j).array() > 0.0).any();
      bleach_decay[j - start] = lit ? std::exp(-a * x0[j][kDose]) : 1.0;
    }
    const Eigen::Map<const Eigen::ArrayXd> eta_chunk(eta.data() + start, n);
    for (Eigen::Index s = 0; s < drive.unit_flux.cols(); ++s) {
      flux = drive.unit_flux.col(s).segment(start, n).array();
      photon_flux = eta_chunk * flux;
      bleach_y = a * photon_flux * h;
      bleach_factor = OneMinusExpOverYOfSmall(bleach_y);
      step_decay = ExpOfSmall<Chunk>(-bleach_y);
      unbleached = photon_flux.sqrt() * bleach_decay * h;
      exposure = unbleached * bleach_factor;
      growth = ExpOfSmall<Chunk>(kappa_ * exposure);
      for (Eigen::Index k = 0; k < n; ++k) {
        if (bleach_y[k] > kSmallArgument) {
          bleach_factor[k] = plant::OneMinusExpOverY(bleach_y[k]);
          step_decay[k] = std::exp(-bleach_y[k]);
          exposure[k] = unbleached[k] * bleach_factor[k];
          growth[k] = ExpOfSmall(kappa_ * exposure[k]);
        }
        if (kappa_ * exposure[k] < -kSmallArgument) growth[k] = std::exp(kappa_ * exposure[k]);
      }
      // dE/deta, its division in vector code too.
      exposure_sensitivity = unbleached * (step_decay - 0.5 * bleach_factor) / eta_chunk;
      for (Eigen::Index k = 0; k < n; ++k) {
        const std::size_t j = start + static_cast<std::size_t>(k);
        CellState& x = out[j].state;
        Eigen::Matrix3d& A = out[j].jacobian;
        Eigen::Vector3d& b = out[j].sensitivity;
        Eigen::Vector3d& gain = out[j].gain_sensitivity;
        const double g = flux[k];
        const double m = x[kMonomer], t = x[kTemperature];
        // The substep's A_s = [[e, a_md, 0], [0, 1, 0], [a_tm, a_td, dT_dT]] and b_s, multiplied
        // out by rows without the zero terms. The sums keep the association of Eigen's 3 x 3
        // products, a0 + (a1 + a2), so that the results are exactly the dense products' (the
        // golden files hold them to it, bit for bit on the machine that wrote them);
        // the lamp off is e = 1, a_md = a_tm = a_td = 0, b_s = 0.
        double e = 1.0, a_md = 0.0, a_tm = 0.0, a_td = 0.0;
        double bs_m = 0.0, bs_d = 0.0, bs_t = 0.0;
        double m_next = m;
        const bool lit = g > 0.0;
        if (lit) {
          e = growth[k];
          m_next = m * e;
          const double dE_deta = exposure_sensitivity[k];
          a_md = -a * kappa_ * exposure[k] * m_next;
          bs_m = kappa_ * m_next * dE_deta;
          bs_d = g * h;
          a_tm = c_h * (1.0 - e);
          a_td = -c_h * a_md;
          bs_t = -c_h * bs_m;
          x[kDose] = x[kDose] + eta[j] * g * h;
          bleach_decay[k] *= step_decay[k];
        }
        x[kTemperature] = t + drive.conduction_k[j] - loss * (t - ambient_k_) + c_h * (m - m_next);
        x[kMonomer] = m_next;
        for (int c = 0; c < 3; ++c) {
          const double a0 = A(0, c), a1 = A(1, c), a2 = A(2, c);
          A(0, c) = lit ? e * a0 + a_md * a1 : a0;
          A(2, c) = lit ? a_tm * a0 + (a_td * a1 + dT_dT * a2) : dT_dT * a2;
        }
        const double b0 = b[0], b1 = b[1], b2 = b[2];
        b[0] = lit ? (e * b0 + a_md * b1) + bs_m : b0;
        b[1] = lit ? b1 + bs_d : b1;
        b[2] = lit ? (a_tm * b0 + (a_td * b1 + dT_dT * b2)) + bs_t : dT_dT * b2;
        if (!with_gain_sensitivity) continue;
        const double g0 = gain[0], g1 = gain[1], g2 = gain[2];
        gain[0] = lit ? e * g0 + a_md * g1 : g0;
        gain[2] = (lit ? a_tm * g0 + (a_td * g1 + dT_dT * g2) : dT_dT * g2) + (m - m_next);
      }
    }
  }
}

}  // namespace curesim::estimation
