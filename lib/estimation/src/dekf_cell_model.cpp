// The DEKF's per-cell reduced model and its Jacobians (see the header for the equations).
#include "curesim/estimation/dekf_cell_model.hpp"

#include <immintrin.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "curesim/plant/grid.hpp"
#include "curesim/plant/physics.hpp"
// The series' instantiations for four AVX lanes are inlined into FourLaneFactors (flattened), so
// the ABI of an out-of-line AVX vector return, which GCC warns of (at the template and where
// this file ends), never applies: the warning is off for this file.
#pragma GCC diagnostic ignored "-Wpsabi"
#include "curesim/plant/small_argument_exp.hpp"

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
  Eigen::VectorXd flux(x_.size());
  UnitPhotonFlux(position_m, power_w, flux);
  return flux;
}

Eigen::VectorXd DekfCellModel::UnitPhotonFlux(double x_m, double y_m, double power_w) const {
  Eigen::VectorXd flux(x_.size() * y_.size());
  UnitPhotonFlux(x_m, y_m, power_w, flux);
  return flux;
}

void DekfCellModel::UnitPhotonFlux(double position_m, double power_w,
                                   Eigen::Ref<Eigen::VectorXd> flux) const {
  const plant::LambertianSource source(power_w, distance_m_);
  for (Eigen::Index j = 0; j < x_.size(); ++j) {
    flux[j] = source.Irradiance((x_[j] - position_m) * (x_[j] - position_m)) / photon_energy_;
  }
}

void DekfCellModel::UnitPhotonFlux(double x_m, double y_m, double power_w,
                                   Eigen::Ref<Eigen::VectorXd> flux) const {
  const plant::LambertianSource source(power_w, distance_m_);
  const Eigen::Index nx = x_.size();
  for (Eigen::Index i = 0; i < y_.size(); ++i) {
    const double across = (y_[i] - y_m) * (y_[i] - y_m);
    for (Eigen::Index j = 0; j < nx; ++j) {
      flux[i * nx + j] = source.Irradiance((x_[j] - x_m) * (x_[j] - x_m) + across) / photon_energy_;
    }
  }
}

void DekfCellModel::ConductionChange(const Eigen::VectorXd& field, double delta,
                                     double delta_across, Eigen::VectorXd& change) const {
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
  if (!is_panel() && n > 1) {
    // The interior cells in vector code, their neighbours as shifted segments; the ends with
    // their mirror cells.
    Eigen::VectorXd change(n);
    const Eigen::Index inner = n - 2;
    for (int s = 0; s < substeps; ++s) {
      change[0] = delta * (field[0] - 2.0 * field[0] + field[1]);
      change.segment(1, inner) =
          delta * ((field.head(inner) - 2.0 * field.segment(1, inner)) + field.tail(inner));
      change[n - 1] = delta * (field[n - 2] - 2.0 * field[n - 1] + field[n - 1]);
      field += change;
      u += change;
    }
  } else {  // a panel (or a strip of one cell)
    Eigen::VectorXd change(n);
    for (int s = 0; s < substeps; ++s) {
      ConductionChange(field, delta, delta_across, change);
      field += change;
      u += change;
    }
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

namespace {

// A cell's state and Jacobians through the interval's substeps, T a double (one cell) or an
// Eigen::Array2d (two cells at once, in vector code: the same operations lane by lane): x, A's
// entries other than its fixed ones (its middle row stays (0, 1, 0) and a_02 = dm/dT 0), b, and
// g's last entry (dm/dc_h and dD/dc_h stay 0).
template <typename T>
struct CellRecursion {
  T m, dose, t;
  T a00, a01, a20, a21, a22;
  T b0, b1, b2, g2;
};

// What a substep takes besides the recursion: the model's constants and the substep's factors.
struct SubstepConstants {
  double a, kappa, c_h, h, loss, dT_dT, ambient;
  bool with_gain_sensitivity;
};

// One lit substep (g > 0): A_s = [[e, a_md, 0], [0, 1, 0], [a_tm, a_td, dT_dT]] and b_s,
// multiplied out by rows without the zero terms. The sums keep the association of Eigen's 3 x 3
// products, a0 + (a1 + a2), so that the results are exactly the dense products' (the golden files
// hold them to it, bit for bit on the machine that wrote them); A's middle row enters as its
// values 0 and 1 where it meets a nonzero entry. The terms of the fixed zeros a_02, g_0 (and so
// the products with A_s's zeros there) are left out: each is a signed zero added to a sum that is
// nonzero or +0 (a_00 > 0, a_22 > 0; a_20 and g_2 are never -0), which it cannot change.
template <typename T>
void LitSubstep(const SubstepConstants& k, const T& g, const T& eta, const T& u, const T& e,
                const T& exposure, const T& exposure_sensitivity, CellRecursion<T>& c) {
  const T m_next = c.m * e;
  const T a_md = (-k.a * k.kappa) * exposure * m_next;
  const T bs_m = k.kappa * m_next * exposure_sensitivity;
  const T bs_d = g * k.h;
  const T a_tm = k.c_h * (1.0 - e);
  const T a_td = -k.c_h * a_md;
  const T bs_t = -k.c_h * bs_m;
  c.dose = c.dose + eta * g * k.h;
  c.t = c.t + u - k.loss * (c.t - k.ambient) + k.c_h * (c.m - m_next);
  const T n01 = e * c.a01 + a_md;
  c.a20 = a_tm * c.a00 + k.dT_dT * c.a20;
  c.a21 = a_tm * c.a01 + (a_td + k.dT_dT * c.a21);
  c.a22 = k.dT_dT * c.a22;
  c.a00 = e * c.a00;
  c.a01 = n01;
  const T n_b0 = (e * c.b0 + a_md * c.b1) + bs_m;
  c.b2 = (a_tm * c.b0 + (a_td * c.b1 + k.dT_dT * c.b2)) + bs_t;
  c.b1 = c.b1 + bs_d;
  c.b0 = n_b0;
  if (k.with_gain_sensitivity) c.g2 = k.dT_dT * c.g2 + (c.m - m_next);
  c.m = m_next;
}

// One dark substep (g = 0): e = 1, a_md = a_tm = a_td = 0, b_s = 0; only the heat decays.
template <typename T>
void DarkSubstep(const SubstepConstants& k, const T& u, CellRecursion<T>& c) {
  c.t = c.t + u - k.loss * (c.t - k.ambient) + k.c_h * (c.m - c.m);
  c.a20 = k.dT_dT * c.a20;
  c.a21 = k.dT_dT * c.a21;
  c.a22 = k.dT_dT * c.a22;
  c.b2 = k.dT_dT * c.b2;
  if (k.with_gain_sensitivity) c.g2 = k.dT_dT * c.g2 + (c.m - c.m);
}

// A substep's factors, which do not depend on the state: the exposure E, dE/deta, and e^-y, by
// which the carried e^(-a D) decays; e = exp(kappa E) follows from E (Growth). T as in
// CellRecursion.
template <typename T>
struct SubstepExposure {
  T exposure, exposure_sensitivity, step_decay;
};

double SquareRoot(double x) { return std::sqrt(x); }
Eigen::Array2d SquareRoot(const Eigen::Array2d& x) { return x.sqrt(); }
double& LaneOf(double& x, int) { return x; }
double& LaneOf(Eigen::Array2d& x, int lane) { return x[lane]; }
double LaneOf(const double& x, int) { return x; }
double LaneOf(const Eigen::Array2d& x, int lane) { return x[lane]; }
constexpr int Lanes(double) { return 1; }
constexpr int Lanes(const Eigen::Array2d&) { return 2; }
// Whether a lane leaves the series' range: one packed comparison for the two lanes, so that the
// usual case (none) costs no lane's extraction and branch.
bool AnyAbove(double x, double bound) { return x > bound; }
bool AnyAbove(const Eigen::Array2d& x, double bound) { return (x > bound).any(); }
bool AnyBelow(double x, double bound) { return x < bound; }
bool AnyBelow(const Eigen::Array2d& x, double bound) { return (x < bound).any(); }

// The exposure of substep s at the unit flux g, from e^(-a D) at its start (`bleach_decay`): the
// series of small_argument_exp.hpp for F(y) (y <= 0.01 per substep at the defaults) and e^-y =
// 1 - y F(y) (within 2 ulp of exp(-y) there, tested), the library's exp and expm1 for a lane
// beyond. Flattened: the series called out of line return their arrays through memory.
template <typename T>
[[gnu::flatten]] SubstepExposure<T> Exposure(double a, double h, const T& g, const T& eta,
                                             const T& bleach_decay) {
  const T photon_flux = eta * g;
  const T bleach_y = a * photon_flux * h;
  T bleach_factor = plant::OneMinusExpOverYOfSmall(bleach_y);
  SubstepExposure<T> f;
  f.step_decay = 1.0 - bleach_y * bleach_factor;
  const T unbleached = SquareRoot(photon_flux) * bleach_decay * h;
  if (AnyAbove(bleach_y, plant::kSmallArgument)) {
    for (int lane = 0; lane < Lanes(g); ++lane) {
      const double y = LaneOf(bleach_y, lane);
      if (y > plant::kSmallArgument) {
        LaneOf(bleach_factor, lane) = plant::OneMinusExpOverY(y);
        LaneOf(f.step_decay, lane) = std::exp(-y);
      }
    }
  }
  f.exposure = unbleached * bleach_factor;
  f.exposure_sensitivity = unbleached * (f.step_decay - 0.5 * bleach_factor) / eta;
  return f;
}

// e = exp(kappa E): the series for |kappa E| <= 1/16 (< 0.05 per substep at the defaults), the
// library's exp for a lane beyond. A pass of its own after the exposures': chained behind them
// in one, the two series' latencies added up and the cells overlapped less.
template <typename T>
[[gnu::flatten]] T Growth(double kappa, const T& exposure) {
  const T kappa_e = kappa * exposure;
  T growth = plant::ExpOfSmall<T>(kappa_e);
  if (AnyBelow(kappa_e, -plant::kSmallArgument)) {
    for (int lane = 0; lane < Lanes(exposure); ++lane) {
      if (LaneOf(kappa_e, lane) < -plant::kSmallArgument) {
        LaneOf(growth, lane) = std::exp(LaneOf(kappa_e, lane));
      }
    }
  }
  return growth;
}

// The same two passes four cells at a time, in AVX where the processor has it (chosen at run
// time): the operations of Exposure and Growth lane by lane, without FMA, so that the results are
// theirs bit for bit (sqrt and division are correctly rounded at any width). Returns the number
// of cells done, a multiple of four; the caller does the rest two at a time.
// (GCC's vector of four doubles: __m256d's, without its may_alias, which a template argument
// drops.)
using FourLanes = double __attribute__((vector_size(32)));

[[gnu::target("avx2"), gnu::flatten]] Eigen::Index FourLaneFactors(
    double a, double h, double kappa, const double* g, const double* eta, Eigen::Index n,
    double* bleach_decay, double* exposure, double* exposure_sensitivity, double* growth) {
  const FourLanes small = _mm256_set1_pd(plant::kSmallArgument);
  const FourLanes minus_small = _mm256_set1_pd(-plant::kSmallArgument);
  Eigen::Index k = 0;
  for (; k + 4 <= n; k += 4) {
    const FourLanes eta4 = _mm256_loadu_pd(eta + k);
    const FourLanes photon_flux = eta4 * _mm256_loadu_pd(g + k);
    const FourLanes bleach_y = a * photon_flux * h;
    FourLanes bleach_factor = plant::OneMinusExpOverYOfSmall(bleach_y);
    FourLanes step_decay = 1.0 - bleach_y * bleach_factor;
    const FourLanes unbleached =
        _mm256_sqrt_pd(photon_flux) * _mm256_loadu_pd(bleach_decay + k) * h;
    if (_mm256_movemask_pd(_mm256_cmp_pd(bleach_y, small, _CMP_GT_OQ)) != 0) {
      for (int lane = 0; lane < 4; ++lane) {
        const double y = bleach_y[lane];
        if (y > plant::kSmallArgument) {
          bleach_factor[lane] = plant::OneMinusExpOverY(y);
          step_decay[lane] = std::exp(-y);
        }
      }
    }
    _mm256_storeu_pd(exposure + k, unbleached * bleach_factor);
    _mm256_storeu_pd(exposure_sensitivity + k,
                     unbleached * (step_decay - 0.5 * bleach_factor) / eta4);
    _mm256_storeu_pd(bleach_decay + k, _mm256_loadu_pd(bleach_decay + k) * step_decay);
  }
  for (Eigen::Index c = 0; c < k; c += 4) {
    const FourLanes kappa_e = kappa * _mm256_loadu_pd(exposure + c);
    FourLanes e = plant::ExpOfSmall(kappa_e);
    if (_mm256_movemask_pd(_mm256_cmp_pd(kappa_e, minus_small, _CMP_LT_OQ)) != 0) {
      for (int lane = 0; lane < 4; ++lane) {
        if (kappa_e[lane] < -plant::kSmallArgument) e[lane] = std::exp(kappa_e[lane]);
      }
    }
    _mm256_storeu_pd(growth + c, e);
  }
  return k;
}

// Lane `lane` of a two- or four-cell recursion, and back (inlined: out of line they went through
// memory, twice per pair).
template <typename T>
[[gnu::always_inline]] inline CellRecursion<double> Lane(const CellRecursion<T>& c, int lane) {
  return {c.m[lane],   c.dose[lane], c.t[lane],  c.a00[lane], c.a01[lane], c.a20[lane],
          c.a21[lane], c.a22[lane],  c.b0[lane], c.b1[lane],  c.b2[lane],  c.g2[lane]};
}
[[gnu::always_inline]] inline void SetLane(const CellRecursion<double>& one, int lane,
                                           CellRecursion<Eigen::Array2d>& c) {
  c.m[lane] = one.m;
  c.dose[lane] = one.dose;
  c.t[lane] = one.t;
  c.a00[lane] = one.a00;
  c.a01[lane] = one.a01;
  c.a20[lane] = one.a20;
  c.a21[lane] = one.a21;
  c.a22[lane] = one.a22;
  c.b0[lane] = one.b0;
  c.b1[lane] = one.b1;
  c.b2[lane] = one.b2;
  c.g2[lane] = one.g2;
}

void Store(const CellRecursion<double>& c, CellPrediction& p) {
  p.state = CellState(c.m, c.dose, c.t);
  p.jacobian << c.a00, c.a01, 0.0, 0.0, 1.0, 0.0, c.a20, c.a21, c.a22;
  p.sensitivity = Eigen::Vector3d(c.b0, c.b1, c.b2);
  p.gain_sensitivity = Eigen::Vector3d(0.0, 0.0, c.g2);
}

// The substeps of four cells at once in AVX (chosen at run time, as FourLaneFactors), for four
// cells lit through every substep, the usual case: LitSubstep lane by lane, without FMA, so the
// two-cell recursion's results bit for bit. Returns false, having written nothing, where a
// substep is dark for one of them. g, the factors and their column strides as PredictCells'.
[[gnu::target("avx2"), gnu::flatten]] bool FourLaneRecursion(
    const SubstepConstants& constants, const CellState* x0, const double* eta, const double* u,
    const double* g, Eigen::Index g_stride, const double* growth, const double* exposure,
    const double* exposure_sensitivity, Eigen::Index factor_stride, Eigen::Index substeps,
    CellPrediction* out) {
  const FourLanes zero = _mm256_setzero_pd();
  for (Eigen::Index s = 0; s < substeps; ++s) {
    if (_mm256_movemask_pd(_mm256_cmp_pd(_mm256_loadu_pd(g + s * g_stride), zero, _CMP_GT_OQ)) !=
        0xF) {
      return false;
    }
  }
  const FourLanes one = _mm256_set1_pd(1.0);
  CellRecursion<FourLanes> c{
      _mm256_set_pd(x0[3][kMonomer], x0[2][kMonomer], x0[1][kMonomer], x0[0][kMonomer]),
      _mm256_set_pd(x0[3][kDose], x0[2][kDose], x0[1][kDose], x0[0][kDose]),
      _mm256_set_pd(x0[3][kTemperature], x0[2][kTemperature], x0[1][kTemperature],
                    x0[0][kTemperature]),
      one,
      zero,
      zero,
      zero,
      one,
      zero,
      zero,
      zero,
      zero};
  const FourLanes eta4 = _mm256_loadu_pd(eta), u4 = _mm256_loadu_pd(u);
  for (Eigen::Index s = 0; s < substeps; ++s) {
    const Eigen::Index f = s * factor_stride;
    LitSubstep<FourLanes>(constants, _mm256_loadu_pd(g + s * g_stride), eta4, u4,
                          _mm256_loadu_pd(growth + f), _mm256_loadu_pd(exposure + f),
                          _mm256_loadu_pd(exposure_sensitivity + f), c);
  }
  for (int lane = 0; lane < 4; ++lane) Store(Lane(c, lane), out[lane]);
  return true;
}

}  // namespace

void DekfCellModel::PredictCells(std::span<const CellState> x0, std::span<const double> eta,
                                 const CellsDrive& drive, double thermal_gain,
                                 bool with_gain_sensitivity, std::span<CellPrediction> out,
                                 common::SimdPath path) const {
  const double h = drive.substep_s;
  const double a = bleach_rate_;
  const double loss = loss_rate_ * h;
  const SubstepConstants constants{a,    kappa_,     thermal_gain, h,
                                   loss, 1.0 - loss, ambient_k_,   with_gain_sensitivity};
  // By chunks of cells: first every substep's factors, which do not depend on the state, four
  // or two cells at a time across the chunk (independent of one another, so the long series
  // overlap); then the cells' substeps, four or two at a time, states and Jacobians in registers.
  // exp(-a D) is carried across the substeps: D' = D + ip h, so exp(-a D') = exp(-a D) e^-y; each
  // interval starts it afresh from the corrected D. With the series for F(y) and exp(kappa E) and
  // e^-y = 1 - y F(y) the substep's four calls of the library (exp twice, expm1, exp of kappa E)
  // become none.
  constexpr int kChunk = 32;
  const Eigen::Index substeps = drive.unit_flux.cols();
  // The chunk's factors by substep, on the stack up to kStackSubsteps substeps (a 50 ms frame of
  // 10 ms plant steps has 5): their heap blocks, too large for malloc's per-thread cache, cost a
  // twentieth of the prediction.
  constexpr Eigen::Index kStackSubsteps = 16;
  const Eigen::Index factors_size = kChunk * substeps;
  std::array<double, 3 * kChunk * kStackSubsteps> stack_factors;
  std::vector<double> heap_factors;
  double* factors = stack_factors.data();
  if (substeps > kStackSubsteps) {
    heap_factors.resize(static_cast<std::size_t>(3 * factors_size));
    factors = heap_factors.data();
  }
  Eigen::Map<Eigen::ArrayXXd> exposure(factors, kChunk, substeps),
      growth(factors + factors_size, kChunk, substeps),
      exposure_sensitivity(factors + 2 * factors_size, kChunk, substeps);
  const auto start_of = [&](std::size_t j) {
    return CellRecursion<double>{x0[j][kMonomer],
                                 x0[j][kDose],
                                 x0[j][kTemperature],
                                 1.0,
                                 0.0,
                                 0.0,
                                 0.0,
                                 1.0,
                                 0.0,
                                 0.0,
                                 0.0,
                                 0.0};
  };
  const bool avx2 = path == common::SimdPath::kAvx2;
  for (std::size_t start = 0; start < x0.size(); start += kChunk) {
    const std::size_t end = std::min(start + kChunk, x0.size());
    const auto n = static_cast<Eigen::Index>(end - start);
    std::array<double, kChunk> bleach_decay;
    for (std::size_t j = start; j < end; ++j) {
      const bool lit = (drive.unit_flux.row(j).array() > 0.0).any();
      bleach_decay[j - start] = lit ? std::exp(-a * x0[j][kDose]) : 1.0;
    }
    // Substep by substep, four cells at a time across the chunk where the processor has AVX, then
    // two (independent of one another, so that the series' long chains overlap), one where it is
    // odd.
    Eigen::Index k = 0;
    for (Eigen::Index s = 0; s < substeps; ++s) {
      const Eigen::Index four_lane =
          avx2 ? FourLaneFactors(a, h, kappa_, drive.unit_flux.col(s).data() + start,
                                 eta.data() + start, n, bleach_decay.data(), &exposure(0, s),
                                 &exposure_sensitivity(0, s), &growth(0, s))
               : 0;
      for (k = four_lane; k + 1 < n; k += 2) {
        const std::size_t j = start + static_cast<std::size_t>(k);
        Eigen::Map<Eigen::Array2d> decay(bleach_decay.data() + k);
        const SubstepExposure<Eigen::Array2d> f =
            Exposure<Eigen::Array2d>(a, h, drive.unit_flux.col(s).segment<2>(j).array(),
                                     Eigen::Array2d(eta[j], eta[j + 1]), decay);
        exposure.col(s).segment<2>(k) = f.exposure;
        exposure_sensitivity.col(s).segment<2>(k) = f.exposure_sensitivity;
        decay *= f.step_decay;  // by 1 exactly where dark (y = 0)
      }
      if (k < n) {
        const std::size_t j = start + static_cast<std::size_t>(k);
        const SubstepExposure<double> f =
            Exposure<double>(a, h, drive.unit_flux(j, s), eta[j], bleach_decay[k]);
        exposure(k, s) = f.exposure;
        exposure_sensitivity(k, s) = f.exposure_sensitivity;
        bleach_decay[k] *= f.step_decay;
      }
      for (k = four_lane; k + 1 < n; k += 2) {
        growth.col(s).segment<2>(k) = Growth<Eigen::Array2d>(kappa_, exposure.col(s).segment<2>(k));
      }
      if (k < n) growth(k, s) = Growth<double>(kappa_, exposure(k, s));
    }
    // Then the cells four at a time where the processor has AVX and they are lit throughout,
    // else two at a time, one where a chunk is odd; a substep lit for one of two cells and dark
    // for the other (only where the flux underflows) goes lane by lane.
    for (k = 0; k + 1 < n; k += 2) {
      const std::size_t j = start + static_cast<std::size_t>(k);
      if (avx2 && k + 3 < n &&
          FourLaneRecursion(constants, &x0[j], &eta[j], drive.conduction_k.data() + j,
                            drive.unit_flux.data() + j, drive.unit_flux.outerStride(),
                            &growth(k, 0), &exposure(k, 0), &exposure_sensitivity(k, 0), kChunk,
                            substeps, &out[j])) {
        k += 2;  // and 2 more by the loop
        continue;
      }
      CellRecursion<Eigen::Array2d> pair;
      for (int lane = 0; lane < 2; ++lane) SetLane(start_of(j + lane), lane, pair);
      const Eigen::Array2d eta_pair(eta[j], eta[j + 1]);
      const Eigen::Array2d u = drive.conduction_k.segment<2>(j).array();
      for (Eigen::Index s = 0; s < substeps; ++s) {
        const Eigen::Array2d g = drive.unit_flux.col(s).segment<2>(j).array();
        // One packed comparison for the two lanes.
        const auto lit = g > 0.0;
        if (lit.all()) {
          LitSubstep<Eigen::Array2d>(constants, g, eta_pair, u, growth.col(s).segment<2>(k),
                                     exposure.col(s).segment<2>(k),
                                     exposure_sensitivity.col(s).segment<2>(k), pair);
        } else if (!lit.any()) {
          DarkSubstep<Eigen::Array2d>(constants, u, pair);
        } else {
          for (int lane = 0; lane < 2; ++lane) {
            CellRecursion<double> one = Lane(pair, lane);
            if (g[lane] > 0.0) {
              LitSubstep<double>(constants, g[lane], eta_pair[lane], u[lane], growth(k + lane, s),
                                 exposure(k + lane, s), exposure_sensitivity(k + lane, s), one);
            } else {
              DarkSubstep<double>(constants, u[lane], one);
            }
            SetLane(one, lane, pair);
          }
        }
      }
      for (int lane = 0; lane < 2; ++lane) Store(Lane(pair, lane), out[j + lane]);
    }
    if (k < n) {
      const std::size_t j = start + static_cast<std::size_t>(k);
      CellRecursion<double> one = start_of(j);
      const double u = drive.conduction_k[j];
      for (Eigen::Index s = 0; s < substeps; ++s) {
        const double g = drive.unit_flux(j, s);
        if (g > 0.0) {
          LitSubstep<double>(constants, g, eta[j], u, growth(k, s), exposure(k, s),
                             exposure_sensitivity(k, s), one);
        } else {
          DarkSubstep<double>(constants, u, one);
        }
      }
      Store(one, out[j]);
    }
  }
}

}  // namespace curesim::estimation
