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
  // By chunks of cells: first every substep's factors, the exposure E, e = exp(kappa E) and
  // dE/deta, which do not depend on the state, by the series of small_argument_exp.hpp in vector
  // code across the chunk (y <= 0.01 and |kappa E| < 0.05 per substep at the defaults), the
  // library's exp and expm1 beyond. exp(-a D) is carried across the substeps: D' = D + ip h, so
  // exp(-a D') = exp(-a D) e^-y; each interval starts it afresh from the corrected D. The
  // substep's four calls (exp twice, expm1, exp of kappa E) thus become none. Then each cell's
  // substeps in turn, its state and Jacobians in registers.
  constexpr int kChunk = 32;
  using Chunk = Eigen::Array<double, Eigen::Dynamic, 1, 0, kChunk, 1>;
  const Eigen::Index substeps = drive.unit_flux.cols();
  Chunk bleach_decay, flux, photon_flux, bleach_y, bleach_factor, step_decay, unbleached;
  Eigen::ArrayXXd exposure(kChunk, substeps), growth(kChunk, substeps),
      exposure_sensitivity(kChunk, substeps);
  for (std::size_t start = 0; start < x0.size(); start += kChunk) {
    const std::size_t end = std::min(start + kChunk, x0.size());
    const auto n = static_cast<Eigen::Index>(end - start);
    bleach_decay.resize(n);
    for (std::size_t j = start; j < end; ++j) {
      const bool lit = (drive.unit_flux.row(j).array() > 0.0).any();
      bleach_decay[j - start] = lit ? std::exp(-a * x0[j][kDose]) : 1.0;
    }
    const Eigen::Map<const Eigen::ArrayXd> eta_chunk(eta.data() + start, n);
    for (Eigen::Index s = 0; s < substeps; ++s) {
      flux = drive.unit_flux.col(s).segment(start, n).array();
      photon_flux = eta_chunk * flux;
      bleach_y = a * photon_flux * h;
      bleach_factor = OneMinusExpOverYOfSmall(bleach_y);
      step_decay = ExpOfSmall<Chunk>(-bleach_y);
      unbleached = photon_flux.sqrt() * bleach_decay * h;
      auto e_s = exposure.col(s).head(n);
      auto growth_s = growth.col(s).head(n);
      e_s = unbleached * bleach_factor;
      growth_s = ExpOfSmall<Chunk>(kappa_ * e_s);
      for (Eigen::Index k = 0; k < n; ++k) {
        if (bleach_y[k] > kSmallArgument) {
          bleach_factor[k] = plant::OneMinusExpOverY(bleach_y[k]);
          step_decay[k] = std::exp(-bleach_y[k]);
          e_s[k] = unbleached[k] * bleach_factor[k];
          growth_s[k] = ExpOfSmall(kappa_ * e_s[k]);
        }
        if (kappa_ * e_s[k] < -kSmallArgument) growth_s[k] = std::exp(kappa_ * e_s[k]);
      }
      exposure_sensitivity.col(s).head(n) =
          unbleached * (step_decay - 0.5 * bleach_factor) / eta_chunk;
      bleach_decay *= step_decay;  // by 1 exactly where dark (y = 0)
    }
    for (Eigen::Index k = 0; k < n; ++k) {
      const std::size_t j = start + static_cast<std::size_t>(k);
      double m = x0[j][kMonomer], dose = x0[j][kDose], t = x0[j][kTemperature];
      // A's first and last rows (its middle row stays (0, 1, 0)), b, and g's first and last
      // entries (its middle one stays 0), from A = I, b = 0, g = 0.
      double a00 = 1.0, a01 = 0.0, a02 = 0.0, a20 = 0.0, a21 = 0.0, a22 = 1.0;
      double b0 = 0.0, b1 = 0.0, b2 = 0.0, g0 = 0.0, g2 = 0.0;
      const double u = drive.conduction_k[j];
      for (Eigen::Index s = 0; s < substeps; ++s) {
        const double g = drive.unit_flux(j, s);
        // The substep's A_s = [[e, a_md, 0], [0, 1, 0], [a_tm, a_td, dT_dT]] and b_s, multiplied
        // out by rows without the zero terms. The sums keep the association of Eigen's 3 x 3
        // products, a0 + (a1 + a2), so that the results are exactly the dense products' (the
        // golden files hold them to it, bit for bit on the machine that wrote them); A's middle
        // row enters as its values 0 and 1. The lamp off is e = 1, a_md = a_tm = a_td = 0,
        // b_s = 0.
        double e = 1.0, a_md = 0.0, a_tm = 0.0, a_td = 0.0;
        double bs_m = 0.0, bs_d = 0.0, bs_t = 0.0;
        double m_next = m;
        const bool lit = g > 0.0;
        if (lit) {
          e = growth(k, s);
          m_next = m * e;
          a_md = -a * kappa_ * exposure(k, s) * m_next;
          bs_m = kappa_ * m_next * exposure_sensitivity(k, s);
          bs_d = g * h;
          a_tm = c_h * (1.0 - e);
          a_td = -c_h * a_md;
          bs_t = -c_h * bs_m;
          dose = dose + eta[j] * g * h;
        }
        t = t + u - loss * (t - ambient_k_) + c_h * (m - m_next);
        if (lit) {
          const double n00 = e * a00 + a_md * 0.0, n01 = e * a01 + a_md * 1.0,
                       n02 = e * a02 + a_md * 0.0;
          a20 = a_tm * a00 + (a_td * 0.0 + dT_dT * a20);
          a21 = a_tm * a01 + (a_td * 1.0 + dT_dT * a21);
          a22 = a_tm * a02 + (a_td * 0.0 + dT_dT * a22);
          a00 = n00;
          a01 = n01;
          a02 = n02;
          const double n_b0 = (e * b0 + a_md * b1) + bs_m;
          b2 = (a_tm * b0 + (a_td * b1 + dT_dT * b2)) + bs_t;
          b1 = b1 + bs_d;
          b0 = n_b0;
        } else {
          a20 = dT_dT * a20;
          a21 = dT_dT * a21;
          a22 = dT_dT * a22;
          b2 = dT_dT * b2;
        }
        if (with_gain_sensitivity) {
          g2 = (lit ? a_tm * g0 + (a_td * 0.0 + dT_dT * g2) : dT_dT * g2) + (m - m_next);
          g0 = lit ? e * g0 + a_md * 0.0 : g0;
        }
        m = m_next;
      }
      CellPrediction& p = out[j];
      p.state = CellState(m, dose, t);
      p.jacobian << a00, a01, a02, 0.0, 1.0, 0.0, a20, a21, a22;
      p.sensitivity = Eigen::Vector3d(b0, b1, b2);
      p.gain_sensitivity = Eigen::Vector3d(g0, 0.0, g2);
    }
  }
}

}  // namespace curesim::estimation
