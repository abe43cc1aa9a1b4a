#pragma once
// The DEKF's reduced model of one cell j over one camera interval, and its Jacobians
// (docs/estimator.md, sections 2-3). Built from configuration only, never from the plant object.
//
// Cell state x = (m, D, T): normalised monomer m = M/M_init [-], photon dose D [einstein/m^2],
// temperature T [K]; parameter eta_j [-]. The interval is split into S substeps of h seconds; in
// substep s the source sits at its mid position and the unit-absorption photon flux at the cell is
// g_s = I(x_j; x_a, phi) / E_ph [einstein/(m^2 s)] (Eq. 1 corrected, model.md section 1). With
// ip = eta g_s, y = a ip h, a = phi_q eps / 2 (0 without bleaching), F(y) = (1 - e^-y) / y
// (plant/physics.hpp, shared with the plant):
//
//   E   = sqrt(ip) e^(-a D) h F(y)                       exposure, exact for constant ip
//   m'  = m exp(kappa E)                                  (Eqs. 2, 5), kappa < 0
//   D'  = D + ip h
//   T'  = T + u - l (T - T_inf) + c_h (m - m')                                       (Eqs. 3, 6)
//
// c_h = G = dH M_init / rho_c [K], the thermal gain (the model's, or the filter's estimate of it),
// l = h_loss h / rho_c. Conduction is a known input: u = delta
// (T_(j-1) + T_(j+1) - 2 T_j) of the temperature *estimates* at the interval's start, sub-stepped
// over the interval like the plant's FTCS and taken as its mean per substep (delta = lambda h /
// (rho_c dx^2), mirror cells at the insulated ends; u = 0 when `conduction` is off). On a panel
// (rows of cells across, row by row as the plant's fields) g_s is the 2-D kernel at the source's
// (x_a, y_a), and u is the plant's 5-point stencil, delta L_x T + delta_y L_y T with delta_y =
// lambda h / (rho_c dy^2), mirror cells on every edge. Taking the
// Laplacian of the estimates, not of the state, means the errors the cells share (all of a zone's
// estimates run low while its eta is learnt) cancel instead of reading as heat from the neighbours.
// The cell is thus decoupled from the others, which keeps the filter's cost linear in the number of
// cells. Evaluation (docs/estimator.md section 2.2): e^(-a D) is carried across the substeps,
// e^(-a D') = e^(-a D) e^-y, F(y) and exp(kappa E) are Taylor series for arguments up to 1/16
// (small_argument_exp.hpp) and e^-y = 1 - y F(y), the library's exp and expm1 beyond.
//
// Jacobians of one substep (e = exp(kappa E)):
//   dm'/dm = e,  dm'/dD = -a kappa E m',  dm'/deta = kappa m' dE/deta,
//   dE/deta = e^(-a D) h sqrt(ip) (e^-y - F(y)/2) / eta,
//   dD'/dD = 1,  dD'/deta = g_s h,
//   dT'/dT = 1 - l,  dT'/dm = c_h (1 - e),  dT'/dD = -c_h dm'/dD,
//   dT'/deta = -c_h dm'/deta,  dT'/dc_h = m - m' (the gain sensitivity g_s);
// over the interval they compose by the chain rule: A <- A_s A, b <- A_s b + b_s, g <- A_s g + g_s.

#include <Eigen/Dense>
#include <span>

#include "curesim/common/cpu_features.hpp"
#include "curesim/config/scenario.hpp"

namespace curesim::estimation {

using CellState = Eigen::Vector3d;  // (m, D, T)

// Indices into CellState.
inline constexpr int kMonomer = 0;
inline constexpr int kDose = 1;
inline constexpr int kTemperature = 2;

// What drives one cell over one interval besides its own state and eta.
struct CellDrive {
  std::span<const double> unit_flux;  // g_s per substep [einstein/(m^2 s)], for eta = 1
  double substep_s = 0.0;             // h
  double conduction_k = 0.0;          // u, temperature change by conduction per substep [K]
};

struct CellPrediction {
  CellState state;                   // x' = f(x, eta)
  Eigen::Matrix3d jacobian;          // A = df/dx
  Eigen::Vector3d sensitivity;       // b = df/deta
  Eigen::Vector3d gain_sensitivity;  // g = df/dc_h, the thermal gain's
};

// What drives every cell over one interval, one row per cell.
struct CellsDrive {
  Eigen::Ref<const Eigen::MatrixXd> unit_flux;     // n x S: row j the g_s of cell j
  double substep_s = 0.0;                          // h
  Eigen::Ref<const Eigen::VectorXd> conduction_k;  // u of each cell, per substep [K]
};

class DekfCellModel {
 public:
  explicit DekfCellModel(const config::Scenario& scenario);

  // f(x, eta) over one interval and its Jacobians, at the thermal gain `thermal_gain` (c_h).
  // eta > 0. Without `with_gain_sensitivity` (a filter that does not estimate the thermal gain)
  // `gain_sensitivity` is left zero and not computed; the rest is the same, bit for bit.
  CellPrediction Predict(const CellState& x, double eta, const CellDrive& drive,
                         double thermal_gain, bool with_gain_sensitivity = true) const;
  // At the model's thermal gain.
  CellPrediction Predict(const CellState& x, double eta, const CellDrive& drive) const {
    return Predict(x, eta, drive, heating_k_);
  }
  // The same for cells at once, cell j from x[j], eta[j] and row j of the drive into out[j], bit
  // for bit as cell by cell (Predict is this for one cell): the substep's factors are evaluated
  // in vector code across the cells, then the Jacobians' composition, four cells at a time in
  // AVX where the processor has AVX2 (the same operations lane by lane), else two; `path`
  // chooses, so that a test can hold the two to each other. Nothing is allocated up to 16
  // substeps; beyond, the table of the factors, 32 cells by the substeps.
  void PredictCells(std::span<const CellState> x, std::span<const double> eta,
                    const CellsDrive& drive, double thermal_gain, bool with_gain_sensitivity,
                    std::span<CellPrediction> out,
                    common::SimdPath path = common::FastestSimdPath()) const;

  // The model's thermal gain G = dH M_init / rho_c [K].
  double thermal_gain() const { return heating_k_; }

  // Unit-absorption photon flux g at every cell of a strip for a source at `position_m` of
  // `power_w` (the strip's row lies under the source's path).
  Eigen::VectorXd UnitPhotonFlux(double position_m, double power_w) const;
  // The same at every cell of a panel, row by row, for a source at (`x_m`, `y_m`).
  Eigen::VectorXd UnitPhotonFlux(double x_m, double y_m, double power_w) const;
  // The two into `flux` (one entry per cell), say a column of a cells x substeps table.
  void UnitPhotonFlux(double position_m, double power_w, Eigen::Ref<Eigen::VectorXd> flux) const;
  void UnitPhotonFlux(double x_m, double y_m, double power_w,
                      Eigen::Ref<Eigen::VectorXd> flux) const;

  // u of every cell, per substep of `substep_s`, over an interval of `substeps` substeps that
  // starts at the temperatures `t` (zero without conduction): the plant's FTCS conduction term
  // applied `substeps` times to `t` (conduction alone), the total change divided by `substeps`.
  // With one substep it is the FTCS term of `t` itself. Sub-stepping gives the input the plant's
  // stability limit, delta = lambda h / (rho_c dx^2) <= 1/2; the FTCS term of `t` held over the
  // whole interval would be an explicit step of S h, unstable once S delta > 1/2 (1 mm cells at
  // the default steps: S delta = 0.67; the estimates' checkerboard mode then grows ~1.65x per
  // frame, docs/estimator.md section 2.1). On a panel the term is the 5-point stencil across the
  // rows too, as the plant's.
  Eigen::VectorXd ConductionPerSubstep(const Eigen::VectorXd& t, double substep_s,
                                       int substeps = 1) const;

  // Irradiance at `power_w`, unit eta, as a fraction of the full-power peak phi_max / (pi d0^2).
  double PeakFraction(double unit_flux) const { return unit_flux / peak_unit_flux_; }
  // Its inverse: the unit flux at `fraction` of the full-power peak.
  double UnitFluxAtPeakFraction(double fraction) const { return fraction * peak_unit_flux_; }

  // The centres of the cells along x (one row's) and of the rows across (one entry on a strip).
  const Eigen::VectorXd& cell_centres() const { return x_; }
  const Eigen::VectorXd& row_centres() const { return y_; }
  Eigen::Index columns() const { return x_.size(); }
  Eigen::Index rows() const { return y_.size(); }
  bool is_panel() const { return y_.size() > 1; }
  // The source's height d0 [m].
  double source_distance() const { return distance_m_; }

 private:
  // One FTCS substep of conduction alone on a panel, delta L_x T + delta_y L_y T, into `change`.
  void ConductionChange(const Eigen::VectorXd& field, double delta, double delta_across,
                        Eigen::VectorXd& change) const;

  Eigen::VectorXd x_;
  Eigen::VectorXd y_;
  double distance_m_;
  double photon_energy_;  // J/mol
  double kappa_;
  double bleach_rate_;            // a
  double heating_k_;              // c_h
  double loss_rate_;              // h_loss / rho_c [1/s]
  double diffusion_rate_;         // lambda / (rho_c dx^2) [1/s], 0 without conduction
  double diffusion_rate_across_;  // lambda / (rho_c dy^2) [1/s] on a panel, else 0
  double ambient_k_;
  double peak_unit_flux_;  // phi_max / (pi d0^2) / E_ph
};

}  // namespace curesim::estimation
