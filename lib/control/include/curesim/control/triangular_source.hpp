#pragma once
// The controller's reduced source model: the triangle of paper Eqs. 7-10, with the corrections of
// model.md sections 1 and 4 (the kinetics need photon flux; absorption enters under the root).
//
//   u_j(U) = g_j u_m tri(x_j - x_a),   tri(s) = max(0, 1 - |s| / w),   U = (u_m, x_a)
//                                                          [u: sqrt(einstein/(m^2 s)), x: m]
//   g_j    = sqrt(eta_j) beta_j                            (Eqs. 1 and 5: u ~ sqrt(I) ~ sqrt(eta))
//   u_m    = sqrt(phi / (pi d0^2 E_ph))                    (Eq. 10 in photon flux; phi [W], d0 [m],
//                                                           E_ph = N_A h c / lambda [J/mol])
//   w      = pi d0                                         (area-matched: u_m w = integral over x
//   of
//                                                           sqrt(I_p) of the Lambertian source)
//
// eta_j is the absorption estimate and beta_j in (0, 1] a bleaching factor (exp(-phi_q eps D_j / 2)
// of Eq. 5, or 1 for none); both are the caller's.
//
// Partial derivatives (the paper's Eqs. 11-13, written as derivatives rather than increments):
//   du_j/du_m = g_j tri(s_j),   du_j/dx_a = g_j u_m sign(s_j) / w  if |s_j| < w,  0 otherwise,
// with s_j = x_j - x_a. At the kinks the triangle has no derivative; the conventions are:
// at s_j = 0 the mean of the one-sided derivatives (0), and at |s_j| = w the cell is outside
// (derivative 0). The footprint of the source is the open support |x_j - x_a| < w.

#include <Eigen/Dense>
#include <vector>

namespace curesim::control {

// The source input U = (u_m, x_a): peak amplitude [sqrt(einstein/(m^2 s))] and position [m].
using SourceInput = Eigen::Vector2d;
inline constexpr Eigen::Index kAmplitude = 0;
inline constexpr Eigen::Index kPosition = 1;

// u_m = sqrt(phi / (pi d0^2 E_ph)); `power_w` < 0 is treated as 0.
double AmplitudeFromPower(double power_w, double distance_m, double photon_energy_j_per_mol);
// phi = pi d0^2 E_ph u_m^2, the inverse of AmplitudeFromPower for u_m >= 0 (u_m < 0 gives 0).
double PowerFromAmplitude(double amplitude, double distance_m, double photon_energy_j_per_mol);
// w = pi d0.
double AreaMatchedHalfWidth(double distance_m);
// g_j = sqrt(eta_j) beta_j (negative eta is treated as 0).
Eigen::VectorXd SourceGain(const Eigen::VectorXd& absorption, const Eigen::VectorXd& bleaching);

class TriangularSource {
 public:
  // Throws std::invalid_argument unless `half_width_m` > 0 and the centres are finite.
  TriangularSource(Eigen::VectorXd cell_centres_m, double half_width_m);

  // tri(x_j - x_a) for every cell.
  Eigen::VectorXd Shape(double position_m) const;
  // u_j(U) for every cell; `gain` is g (N).
  Eigen::VectorXd Evaluate(const Eigen::VectorXd& gain, const SourceInput& input) const;
  // The N x 2 Jacobian [du/du_m, du/dx_a] at U (conventions at the kinks above).
  Eigen::MatrixXd Jacobian(const Eigen::VectorXd& gain, const SourceInput& input) const;
  // Indices of the cells with |x_j - x_a| < w, ascending.
  std::vector<Eigen::Index> Footprint(double position_m) const;

  const Eigen::VectorXd& cell_centres() const { return cell_centres_; }
  double half_width() const { return half_width_; }
  Eigen::Index num_cells() const { return cell_centres_.size(); }

 private:
  Eigen::VectorXd cell_centres_;
  double half_width_;
};

}  // namespace curesim::control
