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
//
// On a panel (docs/mpc.md section 12) the source moves along a pass at y_p and each cell has its
// own triangle: the root kernel K(dx, dy) = d0^2 / (dx^2 + dy^2 + d0^2) of a cell at lateral offset
// dy = y_j - y_p is, along x, a Lorentzian of peak (d0 / c)^2 and x-integral pi d0^2 / c, with
// c = sqrt(dy^2 + d0^2). The triangle with that peak and that integral has half width pi c, so
//   u_j(U) = g_j u_m a_j tri_j(x_j - x_a),   tri_j(s) = max(0, 1 - |s| / w_j),
//   a_j = (d0 / c_j)^2,   w_j = w c_j / d0                    (w = pi d0: w_j = pi c_j),
// with x the pass-local coordinate. Cells whose peak factor is below a cut-off get a_j = 0: they
// are outside the footprint. On the pass's own row (dy = 0) a_j = 1 and w_j = w, the strip's
// triangle; a source built without per-cell factors is the strip's, arithmetic unchanged.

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
// g_j = sqrt(eta_j) exp(-`bleach_rate` D_j) on `cells` only, into those entries of `gain` (N; the
// others are left as they are): bit for bit SourceGain(absorption, (-bleach_rate D).exp()) there.
// Eigen's array exp over the N cells takes its packet polynomial on the cells of its full packets
// and std::exp on the tail after them; so does this, cell by cell.
void BleachedSourceGainOn(const std::vector<Eigen::Index>& cells, const Eigen::VectorXd& absorption,
                          const Eigen::VectorXd& dose, double bleach_rate, Eigen::VectorXd& gain);

class TriangularSource {
 public:
  // Throws std::invalid_argument unless `half_width_m` > 0 and the centres are finite.
  TriangularSource(Eigen::VectorXd cell_centres_m, double half_width_m);
  // Per-cell peak factors a_j >= 0 and half widths w_j > 0 (the panel's triangles above).
  // Throws std::invalid_argument unless the sizes agree and every w_j is finite and > 0.
  TriangularSource(Eigen::VectorXd cell_centres_m, Eigen::VectorXd peak_factors,
                   Eigen::VectorXd half_widths_m);
  // The panel's triangles for cells at pass-local x `cell_centres_m` and lateral offsets
  // `lateral_offsets_m` from the pass, source height d0, row half width w; peak factors below
  // `peak_cutoff` are set to 0 (the cell leaves the footprint).
  static TriangularSource AcrossThePass(Eigen::VectorXd cell_centres_m,
                                        const Eigen::VectorXd& lateral_offsets_m, double distance_m,
                                        double half_width_m, double peak_cutoff);

  // tri(x_j - x_a) for every cell.
  Eigen::VectorXd Shape(double position_m) const;
  // u_j(U) for every cell; `gain` is g (N).
  Eigen::VectorXd Evaluate(const Eigen::VectorXd& gain, const SourceInput& input) const;
  // The N x 2 Jacobian [du/du_m, du/dx_a] at U (conventions at the kinks above).
  Eigen::MatrixXd Jacobian(const Eigen::VectorXd& gain, const SourceInput& input) const;
  // Indices of the cells with |x_j - x_a| < w (w_j, and a_j > 0, per cell), ascending.
  std::vector<Eigen::Index> Footprint(double position_m) const;
  // Shape(position)(j) and Jacobian(gain, input).row(j) of one cell, the same numbers; the
  // Jacobian's row from g_j = `gain` alone.
  double ShapeOf(Eigen::Index j, double position_m) const;
  Eigen::RowVector2d JacobianRowOf(Eigen::Index j, double gain, const SourceInput& input) const;

  const Eigen::VectorXd& cell_centres() const { return cell_centres_; }
  double half_width() const { return half_width_; }  // w; with per-cell widths the largest w_j
  Eigen::Index num_cells() const { return cell_centres_.size(); }
  // True with per-cell peak factors and half widths.
  bool per_cell() const { return peak_.size() > 0; }
  const Eigen::VectorXd& peak_factors() const { return peak_; }   // empty unless per_cell()
  const Eigen::VectorXd& half_widths() const { return widths_; }  // empty unless per_cell()

 private:
  Eigen::VectorXd cell_centres_;
  double half_width_;
  Eigen::VectorXd peak_;    // a_j (per_cell() only)
  Eigen::VectorXd widths_;  // w_j (per_cell() only)
  bool ascending_ = false;  // the cell centres ascend: the strip's footprint is found by bisection
};

}  // namespace curesim::control
