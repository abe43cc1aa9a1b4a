// The whole-scan plan: non-negative fit of dwells and delivery density, and its timed walk.
#include "curesim/control/scan_plan.hpp"

// BleachedColumn evaluates plant::ExpOfSmall on AVX vectors within its AVX2 variant, where it is
// always inlined (small_argument_exp.hpp): GCC's note that an AVX vector returned without AVX
// changes the ABI does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "curesim/common/text.hpp"
#include "curesim/control/normal_matrix.hpp"
#include "curesim/control/plan_kernels.hpp"
#include "curesim/control/plan_nonnegative_qp.hpp"
#include "curesim/plant/physics.hpp"
#include "curesim/plant/small_argument_exp.hpp"

namespace curesim::control {
namespace {

// Two doubles, one SSE2 register; four, one AVX register.
using Pair = double __attribute__((vector_size(16)));
using Quad = double __attribute__((vector_size(32)));

// Through memory, not as return values: an AVX vector returned from a function without AVX
// enabled changes the ABI (they are inlined into the AVX2 kernels anyway).
template <typename Vector>
inline __attribute__((always_inline)) void Load(Vector& v, const double* from) {
  __builtin_memcpy(&v, from, sizeof v);
}

template <typename Vector>
inline __attribute__((always_inline)) void Store(double* to, const Vector& v) {
  __builtin_memcpy(to, &v, sizeof v);
}

// The variable's dose d on each cell and its shape, given as arrays (the dwells).
struct GivenColumn {
  const double* d;
  const double* shape;
  template <typename T>
  inline __attribute__((always_inline)) void At(Eigen::Index r, T& dose_increment,
                                                T& column_shape) const {
    if constexpr (std::is_same_v<T, double>) {
      dose_increment = d[r];
      column_shape = shape[r];
    } else {
      Load(dose_increment, d + r);
      Load(column_shape, shape + r);
    }
  }
};

// A segment's d and shape from the tables at its ends (plan_kernels.hpp); a copy, so that the
// kernel holds the pointers in registers (the column's stores could alias a referenced struct).
struct SegmentColumn {
  SegmentTables t;
  template <typename T>
  inline __attribute__((always_inline)) void At(Eigen::Index r, T& dose_increment,
                                                T& column_shape) const {
    if constexpr (std::is_same_v<T, double>) {
      dose_increment = t.eta[r] * t.u * t.rho * t.square_increment[r];
      column_shape = t.atan_increment[r];
    } else {
      T eta, square_increment;
      Load(eta, t.eta + r);
      Load(square_increment, t.square_increment + r);
      Load(column_shape, t.atan_increment + r);
      dose_increment = eta * t.u * t.rho * square_increment;
    }
  }
};

// One cell of the column (plan_kernels.hpp), the remainder after the vector registers.
template <typename Source>
inline __attribute__((always_inline)) void BleachedCell(Eigen::Index r, double a,
                                                        bool first_variable, const Source& source,
                                                        const double* root_eta,
                                                        const BleachingState& state,
                                                        double* column) {
  double d = 0.0, shape = 0.0;
  source.At(r, d, shape);
  const double half = 0.5 * d;
  const double exponent = a * (state.half_before[r] + half);
  state.beta[r] *= plant::ExpOfSmall(-exponent);
  state.half_before[r] = half;
  if (first_variable || exponent > kSmallBleachExponent) {
    state.beta[r] = std::exp(-a * (state.dose[r] + 0.5 * d));
  }
  state.dose[r] += d;
  column[r] = root_eta[r] * shape * state.beta[r];
}

// Bit l set where lane l of `v` is above `bound`.
inline int LanesAbove(Pair v, double bound) {
  return _mm_movemask_pd(_mm_cmpgt_pd(v, _mm_set1_pd(bound)));
}

__attribute__((target("avx2"))) inline int LanesAbove(Quad v, double bound) {
  return _mm256_movemask_pd(_mm256_cmp_pd(v, _mm256_set1_pd(bound), _CMP_GT_OQ));
}

// The column in vector registers of L lanes, each cell by the operations of BleachedCell. The
// cells that need the exp get it after the loop (their beta and column then overwritten), so that
// no call interrupts the loop and its registers: the loop lists their chunks (first row times 16
// plus the lanes' bits) and stores their arguments. The first variable (every cell's exp) is its
// own instance, so that the loop does not test for it.
template <typename Vector, bool kFirstVariable, typename Source>
inline __attribute__((always_inline)) void BleachedColumnLanes(Eigen::Index m, double a,
                                                               const Source source,
                                                               const double* root_eta,
                                                               const BleachingState& state,
                                                               double* column) {
  constexpr int kLanes = sizeof(Vector) / sizeof(double);
  constexpr int kLaneBits = 16;
  double* const beta = state.beta;
  double* const half_before = state.half_before;
  double* const dose = state.dose;
  double* const exp_argument = state.exp_argument;
  Eigen::Index* const exp_chunk = state.exp_chunk;
  Eigen::Index chunks_with_exps = 0;
  Eigen::Index r = 0;
  for (; r + kLanes <= m; r += kLanes) {
    Vector d, shape;
    source.At(r, d, shape);
    Vector half_before_lanes, bleached, dose_before, root_eta_lanes;
    Load(half_before_lanes, half_before + r);
    Load(bleached, beta + r);
    Load(dose_before, dose + r);
    Load(root_eta_lanes, root_eta + r);
    const Vector half = 0.5 * d;
    const Vector exponent = a * (half_before_lanes + half);
    bleached *= plant::ExpOfSmall(-exponent);
    Store(half_before + r, half);
    Store(beta + r, bleached);
    Store(dose + r, dose_before + d);
    Store(column + r, root_eta_lanes * shape * bleached);
    const int lanes =
        kFirstVariable ? (1 << kLanes) - 1 : LanesAbove(exponent, kSmallBleachExponent);
    if (lanes != 0) {
      Store(exp_argument + r, -a * (dose_before + 0.5 * d));
      exp_chunk[chunks_with_exps++] = r * kLaneBits + lanes;
    }
  }
  for (; r < m; ++r) BleachedCell(r, a, kFirstVariable, source, root_eta, state, column);
  for (Eigen::Index i = 0; i < chunks_with_exps; ++i) {
    const Eigen::Index chunk = exp_chunk[i] / kLaneBits;
    for (auto bits = static_cast<unsigned>(exp_chunk[i] % kLaneBits); bits != 0; bits &= bits - 1) {
      const Eigen::Index row = chunk + __builtin_ctz(bits);
      double d = 0.0, shape = 0.0;
      source.At(row, d, shape);  // the same numbers as in the loop
      beta[row] = std::exp(exp_argument[row]);
      column[row] = root_eta[row] * shape * beta[row];
    }
  }
}

// The dwell's column, or the segments' columns one after the other in one call.
template <typename Vector>
inline __attribute__((always_inline)) void BleachedColumns(
    Eigen::Index m, double a, bool first_variable, const GivenColumn& dwell, const double* root_eta,
    const BleachingState& state, double* column) {
  if (first_variable) {
    BleachedColumnLanes<Vector, true>(m, a, dwell, root_eta, state, column);
  } else {
    BleachedColumnLanes<Vector, false>(m, a, dwell, root_eta, state, column);
  }
}

template <typename Vector>
inline __attribute__((always_inline)) void BleachedColumns(
    Eigen::Index m, double a, bool first_variable, const SegmentList& list, const double* root_eta,
    const BleachingState& state, double* columns) {
  Eigen::Index s = 0;
  if (first_variable && list.count > 0) {
    BleachedColumnLanes<Vector, true>(m, a, SegmentColumn{list.segments[0]}, root_eta, state,
                                      columns);
    s = 1;
  }
  for (; s < list.count; ++s) {
    BleachedColumnLanes<Vector, false>(m, a, SegmentColumn{list.segments[s]}, root_eta, state,
                                       columns + s * list.column_stride);
  }
}

template <typename Source>
__attribute__((target("avx2"))) void BleachedColumnsAvx2(Eigen::Index m, double a,
                                                         bool first_variable, const Source& source,
                                                         const double* root_eta,
                                                         const BleachingState& state,
                                                         double* column) {
  BleachedColumns<Quad>(m, a, first_variable, source, root_eta, state, column);
}

template <typename Source>
void BleachedColumnsSse2(Eigen::Index m, double a, bool first_variable, const Source& source,
                         const double* root_eta, const BleachingState& state, double* column) {
  BleachedColumns<Pair>(m, a, first_variable, source, root_eta, state, column);
}

template <typename Source>
inline __attribute__((always_inline)) void BleachedColumnsOnPath(
    common::SimdPath path, Eigen::Index m, double a, bool first_variable, const Source& source,
    const double* root_eta, const BleachingState& state, double* column) {
  (path == common::SimdPath::kAvx2
       ? BleachedColumnsAvx2<Source>
       : BleachedColumnsSse2<Source>)(m, a, first_variable, source, root_eta, state, column);
}

}  // namespace

// Only the choice of the kernel, so that it inlines into its caller here.
void BleachedColumn(common::SimdPath path, Eigen::Index m, double a, bool first_variable,
                    const double* d, const double* shape, const double* root_eta,
                    const BleachingState& state, double* column) {
  BleachedColumnsOnPath(path, m, a, first_variable, GivenColumn{d, shape}, root_eta, state, column);
}

void BleachedSegmentColumns(common::SimdPath path, Eigen::Index m, double a, bool first_variable,
                            const SegmentList& segments, const double* root_eta,
                            const BleachingState& state, double* columns) {
  BleachedColumnsOnPath(path, m, a, first_variable, segments, root_eta, state, columns);
}

namespace {

constexpr int kLookAheadSteps = 6;  // > the steps of a full ramp-down at the default slew

// integral_0^s K(y)^2 dy = (d0 / 2) (d0 s / (s^2 + d0^2) + atan(s / d0)), from atan(s / d0),
// which the atan tables take too.
double SquareIntegral(double s, double d0, double atan_of_s_over_d0) {
  return 0.5 * d0 * (d0 * s / (s * s + d0 * d0) + atan_of_s_over_d0);
}

// The plan's density at `at`, advancing the segment cursor `s` (positions only increase).
double DensityAt(const ScanPlan& plan, double at, Eigen::Index& s) {
  const Eigen::Index num_segments = plan.density.size();
  while (s + 1 < num_segments && at >= plan.breaks(s + 1) - plant::kArrivalTolerance_m) ++s;
  return num_segments == 0 ? 0.0 : plan.density(s);
}

// The bleaching factors beta = exp(-a (dose before + d / 2)) of Exposures, per fitted cell. From
// one variable to the next, beta changes by the factor exp(-a (d_before + d) / 2): where that
// exponent is small (the cells the variable hardly reaches, most of them) beta is carried as a
// running product of the factor's Taylor polynomial, else it is the exp of its whole exponent (the
// first variable too), which also ends the product's drift of rounding.
struct BleachingWorkspace {
  // On the m cells of `state`: beta 1 and no increment before the first variable.
  BleachingWorkspace(Eigen::Index m, const BleachingState& cells) : state(cells) {
    std::fill_n(state.beta, m, 1.0);
    std::fill_n(state.half_before, m, 0.0);
  }
  BleachingState state;
  bool first_variable = true;
};

// One dwell of Exposures: its bleaching factors from its dose d on each cell, the dose added to
// the dose so far, and its column sqrt(eta) shape beta (plan_kernels.hpp).
void AddBleachedColumn(Eigen::Index m, double a, const double* d, const double* shape,
                       const double* root_eta, BleachingWorkspace& w, double* column) {
  BleachedColumn(common::FastestSimdPath(), m, a, w.first_variable, d, shape, root_eta, w.state,
                 column);
  w.first_variable = false;
}

// The segments of Exposures, their doses and shapes from the tables' increments.
void AddBleachedSegmentColumns(Eigen::Index m, double a, const SegmentList& segments,
                               const double* root_eta, BleachingWorkspace& w, double* columns) {
  if (segments.count == 0) return;
  BleachedSegmentColumns(common::FastestSimdPath(), m, a, w.first_variable, segments, root_eta,
                         w.state, columns);
  w.first_variable = false;
}

}  // namespace

bool ScanPlanSettings::IsValid(std::string* error) const {
  const auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  using common::ShortestText;
  // Written as !(value > bound) so that NaN fails too.
  if (!(x_end_m > x_start_m)) {
    return fail("x_end_m = " + ShortestText(x_end_m) +
                " must be > x_start_m = " + ShortestText(x_start_m));
  }
  const std::pair<const char*, double> positive[] = {{"distance_m", distance_m},
                                                     {"node_spacing_m", node_spacing_m},
                                                     {"amplitude_max", amplitude_max},
                                                     {"velocity_max", velocity_max},
                                                     {"control_period_s", control_period_s},
                                                     {"power_slew", power_slew}};
  for (const auto& [name, value] : positive) {
    if (!(value > 0.0))
      return fail(std::string(name) + " = " + ShortestText(value) + " must be > 0");
  }
  const std::pair<const char*, double> non_negative[] = {
      {"bleach_rate", bleach_rate},
      {"smoothing", smoothing},
      {"fit_reach_behind_m", fit_reach_behind_m}};
  for (const auto& [name, value] : non_negative) {
    if (!(value >= 0.0)) {
      return fail(std::string(name) + " = " + ShortestText(value) + " must be >= 0");
    }
  }
  return true;
}

ScanPlanner::ScanPlanner(Eigen::VectorXd cell_centres_m, const ScanPlanSettings& settings)
    : x_(std::move(cell_centres_m)), settings_(settings) {
  const ScanPlanSettings& s = settings_;
  if (std::string error; !s.IsValid(&error)) {
    throw std::invalid_argument("ScanPlanner: " + error);
  }
  const int segments =
      std::max(1, static_cast<int>(std::lround((s.x_end_m - s.x_start_m) / s.node_spacing_m)));
  grid_ = Eigen::VectorXd::LinSpaced(segments + 1, s.x_start_m, s.x_end_m);
  for (Eigen::Index j = 0; j < x_.size(); ++j) {
    if (x_(j) >= s.x_start_m && x_(j) <= s.x_end_m) fit_cells_.push_back(j);
  }
  const auto m = static_cast<Eigen::Index>(fit_cells_.size());
  atan_.resize(m, grid_.size());
  square_.resize(m, grid_.size());
  const double d0 = s.distance_m;
  for (Eigen::Index r = 0; r < m; ++r) {
    const double xj = x_(fit_cells_[static_cast<std::size_t>(r)]);
    for (Eigen::Index i = 0; i < grid_.size(); ++i) {
      const double at = std::atan((grid_(i) - xj) / d0);
      atan_(r, i) = d0 * at;
      square_(r, i) = SquareIntegral(grid_(i) - xj, d0, at);
    }
  }
  atan_increment_ = atan_.rightCols(segments) - atan_.leftCols(segments);
  square_increment_ = square_.rightCols(segments) - square_.leftCols(segments);
}

double ScanPlanner::SlewUp(double u) const {
  const double u_max = settings_.amplitude_max;
  return std::sqrt(std::min(u_max * u_max, u * u + settings_.power_slew * u_max * u_max));
}

double ScanPlanner::SlewDown(double u) const {
  const double u_max = settings_.amplitude_max;
  return std::sqrt(std::max(0.0, u * u - settings_.power_slew * u_max * u_max));
}

double ScanPlanner::RampDownExposure(double u) const {
  double total = 0.0;
  for (int i = 0; i < 1000 && u > 0.0; ++i) {
    u = SlewDown(u);
    total += u * settings_.control_period_s;
  }
  return total;
}

ScanPlan ScanPlanner::Fit(double position_m, const Eigen::VectorXd& need,
                          const Eigen::VectorXd& absorption, const Eigen::VectorXd& dose,
                          const Eigen::VectorXd& previous_packed, double amplitude_now) const {
  return FitOnce(position_m, need, absorption, dose, previous_packed, amplitude_now);
}

// Where the remaining path starts and how the fit's variables [w_0, rho_first .. rho_last, w_E]
// are laid out.
struct ScanPlanner::FitLayout {
  double p = 0.0;  // the current position, clamped to [x_start, x_end]
  bool at_end = false;
  int first = 0;  // grid segment of the first remaining segment (cut at p)
  int num_segments = 0;
  int start_var = -1;  // -1: no start dwell
  int seg_var0 = 0;
  int end_var = 0;
  int num_vars = 0;
  Eigen::Index first_row = 0;  // the first fitted cell within the reach behind p
};

// The previous plan's `packed` (the bleaching path and the warm start), read as non-negative.
struct ScanPlanner::PreviousPlan {
  const Eigen::VectorXd& packed;
  int n_grid;
  bool have = packed.size() == n_grid + 2;
  double Density(int grid_segment) const {
    return have ? std::max(0.0, packed(1 + grid_segment)) : 0.0;
  }
  double Start() const { return have ? std::max(0.0, packed(0)) : 0.0; }
  double End() const { return have ? std::max(0.0, packed(n_grid + 1)) : 0.0; }
};

// The least-squares data over the fitted cells: G (cells x variables, the end dwell's column
// among them) and the target N_j minus the minimum end dwell's exposure.
struct ScanPlanner::FitSystem {
  Eigen::MatrixXd g;
  Eigen::VectorXd target;
};

ScanPlan ScanPlanner::FitOnce(double position_m, const Eigen::VectorXd& need,
                              const Eigen::VectorXd& absorption, const Eigen::VectorXd& dose,
                              const Eigen::VectorXd& previous_packed, double amplitude_now) const {
  const FitLayout layout = Layout(position_m);
  const PreviousPlan previous{previous_packed, num_grid_segments()};
  ScanPlan plan;
  plan.position_m = layout.p;
  plan.breaks = Breaks(layout);
  // Minimum end dwell: the ramp-down from the amplitude the source arrives with.
  const double arrival =
      layout.at_end ? amplitude_now
                    : std::min(settings_.amplitude_max,
                               previous.Density(num_grid_segments() - 1) * settings_.velocity_max);
  const double end_minimum = RampDownExposure(arrival);

  const FitSystem system = Exposures(layout, previous, need, absorption, dose, end_minimum);
  Eigen::MatrixXd h = NormalMatrix(system.g);
  const Eigen::VectorXd f = system.g.transpose() * system.target;
  Regularise(layout, plan.breaks, h);
  const NonNegativeQpSolution solution =
      SolveNonNegativeQp(h, f, WarmStart(layout, previous, end_minimum));
  plan.iterations = solution.iterations;
  plan.converged = solution.converged;
  Unpack(layout, system, solution.v, end_minimum, plan);
  return plan;
}

ScanPlanner::FitLayout ScanPlanner::Layout(double position_m) const {
  const ScanPlanSettings& st = settings_;
  const int n_grid = num_grid_segments();
  FitLayout layout;
  layout.p = std::clamp(position_m, st.x_start_m, st.x_end_m);
  layout.at_end = layout.p >= st.x_end_m - NearEnd();
  // Grid segments still ahead: the first one is cut at p.
  layout.first = layout.at_end ? n_grid : n_grid - 1;
  for (int i = 0; i < n_grid; ++i) {
    if (grid_(i + 1) > layout.p + plant::kArrivalTolerance_m) {
      layout.first = i;
      break;
    }
  }
  layout.num_segments = layout.at_end ? 0 : n_grid - layout.first;
  // The start dwell exists only at x_start: mid-scan, the first segment's density already says
  // "slow down here", and a dwell there would make the source stop and go at low power.
  const bool at_start = layout.p <= st.x_start_m + plant::kArrivalTolerance_m;
  layout.start_var = layout.at_end || !at_start ? -1 : 0;
  layout.seg_var0 = layout.start_var + 1;
  layout.end_var = layout.seg_var0 + layout.num_segments;
  layout.num_vars = layout.end_var + 1;
  const double reach_from = layout.p - st.fit_reach_behind_m;
  while (layout.first_row < static_cast<Eigen::Index>(fit_cells_.size()) &&
         x_(fit_cells_[static_cast<std::size_t>(layout.first_row)]) < reach_from) {
    ++layout.first_row;
  }
  return layout;
}

Eigen::VectorXd ScanPlanner::Breaks(const FitLayout& layout) const {
  Eigen::VectorXd breaks(layout.num_segments + 1);
  breaks(0) = layout.p;
  for (int s = 1; s <= layout.num_segments; ++s) breaks(s) = grid_(layout.first + s);
  if (layout.num_segments == 0) breaks(0) = settings_.x_end_m;
  return breaks;
}

// P_j of the header note, column by column: each variable's effective exposure of each fitted
// cell, with the bleaching factors along the previous plan's dose. The variables are taken in
// time order (start dwell, segments, end dwell), each over all fitted cells at once, so that the
// arithmetic around the exps runs on contiguous columns; each cell's sums are in the same order
// as a cell-by-cell loop.
ScanPlanner::FitSystem ScanPlanner::Exposures(const FitLayout& layout, const PreviousPlan& previous,
                                              const Eigen::VectorXd& need,
                                              const Eigen::VectorXd& absorption,
                                              const Eigen::VectorXd& dose,
                                              double end_minimum) const {
  const ScanPlanSettings& st = settings_;
  const double d0 = st.distance_m;
  const double u_max = st.amplitude_max;
  const double a = st.bleach_rate;
  const double p = layout.p;
  const Eigen::Index r0 = layout.first_row;
  const auto m = static_cast<Eigen::Index>(fit_cells_.size()) - r0;
  // The fitted cells' columns in one allocation: their centres, eta, sqrt(eta), the dose so far,
  // the bleaching state and its exps' arguments, a dwell's dose and kernel, and the increments of
  // the atan and K^2 tables over the first segment, from p.
  enum CellColumn {
    kCentre,
    kEta,
    kRootEta,
    kDoseSoFar,
    kBeta,
    kHalfIncrementBefore,
    kExpArgument,
    kIncrement,
    kKernel,
    kAtanIncrementFromP,
    kSquareIncrementFromP,
    kCellColumns
  };
  Eigen::ArrayXXd cells(m, kCellColumns);
  auto xj = cells.col(kCentre);
  auto eta = cells.col(kEta);
  auto root_eta = cells.col(kRootEta);
  auto dose_so_far = cells.col(kDoseSoFar);
  for (Eigen::Index r = 0; r < m; ++r) {
    const Eigen::Index j = fit_cells_[static_cast<std::size_t>(r0 + r)];
    xj(r) = x_(j);
    eta(r) = std::max(0.0, absorption(j));
    root_eta(r) = std::sqrt(eta(r));
    dose_so_far(r) = dose(j);
  }
  Eigen::MatrixXd g(m, layout.num_vars);
  Eigen::Matrix<Eigen::Index, Eigen::Dynamic, 1> exp_chunks(m);  // scratch, not initialised
  BleachingWorkspace bleaching(
      m, BleachingState{cells.col(kBeta).data(), cells.col(kHalfIncrementBefore).data(),
                        dose_so_far.data(), cells.col(kExpArgument).data(), exp_chunks.data()});
  // A dwell's column: its dose d on each cell and its shape, K.
  auto increment = cells.col(kIncrement);
  auto kernel = cells.col(kKernel);
  const auto add_dwell = [&](int var) {
    AddBleachedColumn(m, a, increment.data(), kernel.data(), root_eta.data(), bleaching,
                      g.col(var).data());
  };
  // Start dwell.
  if (layout.start_var >= 0) {
    kernel = d0 * d0 / ((xj - p).square() + d0 * d0);
    increment = eta * u_max * previous.Start() * kernel * kernel;
    add_dwell(layout.start_var);
  }
  // Segments; the first is cut at p, the others span two grid nodes (their increments of the
  // tables are the constructor's).
  auto atan_increment_from_p = cells.col(kAtanIncrementFromP);
  auto square_increment_from_p = cells.col(kSquareIncrementFromP);
  if (layout.num_segments > 0) {
    const int node = layout.first + 1;  // the end of the first segment
    for (Eigen::Index r = 0; r < m; ++r) {
      const double at = std::atan((p - xj(r)) / d0);
      atan_increment_from_p(r) = atan_(r0 + r, node) - d0 * at;
      square_increment_from_p(r) = square_(r0 + r, node) - SquareIntegral(p - xj(r), d0, at);
    }
  }
  std::vector<SegmentTables> segments(static_cast<std::size_t>(layout.num_segments));
  for (int s = 0; s < layout.num_segments; ++s) {
    const int grid_segment = layout.first + s;
    const double rho = previous.Density(grid_segment);
    const double u = std::min(u_max, rho * st.velocity_max);
    segments[static_cast<std::size_t>(s)] = {
        eta.data(), u, rho,
        s == 0 ? square_increment_from_p.data() : square_increment_.col(grid_segment).data() + r0,
        s == 0 ? atan_increment_from_p.data() : atan_increment_.col(grid_segment).data() + r0};
  }
  AddBleachedSegmentColumns(m, a, SegmentList{segments.data(), layout.num_segments, m},
                            root_eta.data(), bleaching, g.col(layout.seg_var0).data());
  // End dwell.
  kernel = d0 * d0 / ((xj - st.x_end_m).square() + d0 * d0);
  increment = eta * u_max * (previous.End() + end_minimum) * kernel * kernel;
  add_dwell(layout.end_var);
  const auto end_column = g.col(layout.end_var);
  Eigen::VectorXd target(m);
  for (Eigen::Index r = 0; r < m; ++r) {
    target(r) = std::max(0.0, need(fit_cells_[static_cast<std::size_t>(r0 + r)])) -
                end_minimum * end_column(r);
  }
  return {std::move(g), std::move(target)};
}

// The smoothing term lambda sum_s (rho_s - rho_s+1)^2 on the normal matrix, and a tiny ridge.
void ScanPlanner::Regularise(const FitLayout& layout, const Eigen::VectorXd& breaks,
                             Eigen::MatrixXd& h) const {
  const ScanPlanSettings& st = settings_;
  const int num_segments = layout.num_segments;
  if (num_segments > 1 && st.smoothing > 0.0) {
    double mean_diagonal = 0.0;
    for (int s = 0; s < num_segments; ++s) {
      mean_diagonal += h(layout.seg_var0 + s, layout.seg_var0 + s);
    }
    mean_diagonal /= num_segments;
    const double lambda = st.smoothing * mean_diagonal;
    // At x_start (while the start dwell is planned) the pairs within a kernel width (pi d0) of it
    // are left free: there the dwell and the first densities resolve the half kernel the first
    // cells see, and a smoothed density would take exposure from the dwell (the source would
    // leave before reaching full power).
    const double free_until =
        layout.start_var >= 0 ? st.x_start_m + std::numbers::pi * st.distance_m : -1.0;
    for (int s = 0; s + 1 < num_segments; ++s) {
      if (breaks(s + 1) < free_until) continue;
      const int i = layout.seg_var0 + s;
      h(i, i) += lambda;
      h(i + 1, i + 1) += lambda;
      h(i, i + 1) -= lambda;
      h(i + 1, i) -= lambda;
    }
  }
  h.diagonal().array() += 1e-10 * std::max(h.diagonal().maxCoeff(), 1e-300);
}

// The previous plan on the current layout. Without one (a cold start) every variable starts free:
// one solve, then the few that leave at zero, rather than Lawson-Hanson's growth from v = 0, one
// variable and one factorisation at a time.
Eigen::VectorXd ScanPlanner::WarmStart(const FitLayout& layout, const PreviousPlan& previous,
                                       double end_minimum) const {
  Eigen::VectorXd warm = Eigen::VectorXd::Ones(layout.num_vars);
  if (previous.have) {
    if (layout.start_var >= 0) warm(layout.start_var) = previous.Start();
    for (int s = 0; s < layout.num_segments; ++s) {
      warm(layout.seg_var0 + s) = previous.Density(layout.first + s);
    }
    warm(layout.end_var) = std::max(0.0, previous.End() - end_minimum);
  }
  return warm;
}

void ScanPlanner::Unpack(const FitLayout& layout, const FitSystem& system, const Eigen::VectorXd& v,
                         double end_minimum, ScanPlan& plan) const {
  const int n_grid = num_grid_segments();
  plan.start_dwell = layout.start_var >= 0 ? v(layout.start_var) : 0.0;
  plan.density = v.segment(layout.seg_var0, layout.num_segments);
  plan.end_dwell = v(layout.end_var) + end_minimum;
  plan.delivered = Eigen::VectorXd::Zero(x_.size());
  const Eigen::VectorXd fitted = system.g * v + end_minimum * system.g.col(layout.end_var);
  for (Eigen::Index r = 0; r < fitted.size(); ++r) {
    plan.delivered(fit_cells_[static_cast<std::size_t>(layout.first_row + r)]) = fitted(r);
  }
  plan.packed = Eigen::VectorXd::Zero(n_grid + 2);
  plan.packed(0) = plan.start_dwell;
  for (int s = 0; s < layout.num_segments; ++s) {
    plan.packed(1 + layout.first + s) = plan.density(s);
  }
  plan.packed(n_grid + 1) = plan.end_dwell;
}

// Where the walk is after a step.
struct ScanPlanner::WalkState {
  double y = 0.0;           // position [m]
  double u = 0.0;           // amplitude over the step
  double start_left = 0.0;  // w_0 still to deliver
  double end_left = 0.0;    // w_E still to deliver
  Eigen::Index seg = 0;     // the plan's segment at y
};

PlannedInputs ScanPlanner::Walk(const ScanPlan& plan, double amplitude_now, int steps) const {
  const ScanPlanSettings& st = settings_;
  PlannedInputs out;
  out.amplitude.resize(steps);
  out.position.resize(steps);
  out.start_dwell_left.resize(steps);
  WalkState w;
  w.y = plan.position_m;
  w.u = std::clamp(amplitude_now, 0.0, st.amplitude_max);
  w.start_left = plan.start_dwell;
  w.end_left = plan.end_dwell;
  for (int i = 0; i < steps; ++i) {
    if (w.y >= st.x_end_m - NearEnd()) {
      RampDownAtTheEnd(w);
    } else {
      const double target = w.start_left > 0.0 ? StartDwellTarget(plan, w) : DensityTarget(plan, w);
      w.u = std::clamp(target, SlewDown(w.u), SlewUp(w.u));
      Advance(plan, w);
    }
    out.amplitude(i) = w.u;
    out.position(i) = w.y;
    out.start_dwell_left(i) = w.start_left;
  }
  return out;
}

void ScanPlanner::RampDownAtTheEnd(WalkState& w) const {
  const double dt = settings_.control_period_s;
  const double u_max = settings_.amplitude_max;
  // Largest of (up, hold, down) whose step plus the ramp-down after it fits the end dwell; a rest
  // smaller than half a step at the lowest switchable power is not worth keeping on.
  const double tolerance = 1e-9 * u_max * dt;
  double next = SlewDown(w.u);
  if (w.end_left > 0.5 * SlewUp(0.0) * dt) {
    for (const double candidate : {SlewUp(w.u), w.u}) {
      if (candidate >= SlewUp(0.0) - tolerance &&
          candidate * dt + RampDownExposure(candidate) <= w.end_left + tolerance) {
        next = candidate;
        break;
      }
    }
  }
  w.u = next;
  w.end_left = std::max(0.0, w.end_left - w.u * dt);
  w.y = settings_.x_end_m;
}

double ScanPlanner::StartDwellTarget(const ScanPlan& plan, const WalkState& w) const {
  const double dt = settings_.control_period_s;
  const double u_max = settings_.amplitude_max;
  // Full power, but ramp down in time for the density that follows the dwell: the dwell left
  // after this step must cover the ramp from this step's power to the moving one.
  const double next_density = plan.density.size() == 0 ? 0.0 : plan.density(0);
  const double moving = std::min(u_max, next_density * settings_.velocity_max);
  double target = u_max;
  const double up = SlewUp(w.u);
  if (w.start_left - up * dt <
      RampDownExposure(up) - RampDownExposure(std::max(moving, SlewDown(up)))) {
    target = std::max(moving, SlewDown(w.u));
    if (w.start_left - w.u * dt >=
        RampDownExposure(w.u) - RampDownExposure(std::max(moving, SlewDown(w.u)))) {
      target = w.u;
    }
  }
  return target;
}

double ScanPlanner::DensityTarget(const ScanPlan& plan, const WalkState& w) const {
  const ScanPlanSettings& st = settings_;
  const double dt = st.control_period_s;
  const double u_max = st.amplitude_max;
  const Eigen::Index num_segments = plan.density.size();
  // Mean density over the next step's maximum travel.
  const double reach = std::min(st.x_end_m, w.y + st.velocity_max * dt);
  Eigen::Index s = w.seg;
  double mass = 0.0;
  double at = w.y;
  while (at < reach - plant::kArrivalTolerance_m && num_segments > 0) {
    const double rho = DensityAt(plan, at, s);
    const double stop = std::min(reach, plan.breaks(s + 1));
    mass += rho * (stop - at);
    at = stop;
    if (s + 1 >= num_segments) break;
  }
  const double mean = reach > w.y ? mass / (reach - w.y) : 0.0;
  double target = std::min(u_max, mean * st.velocity_max);
  // Ramp down early for a lower density ahead: a lower power only slows the source (the density
  // is kept), a power the slew cannot bring down in time over-delivers.
  Eigen::Index s_ahead = w.seg;
  for (int k = 1; k <= kLookAheadSteps; ++k) {
    const double ahead = w.y + k * st.velocity_max * dt;
    if (ahead >= st.x_end_m - plant::kArrivalTolerance_m || num_segments == 0) break;
    double cap = std::min(u_max, DensityAt(plan, ahead, s_ahead) * st.velocity_max);
    for (int r = 0; r < k; ++r) cap = SlewUp(cap);
    target = std::min(target, cap);
  }
  return target;
}

void ScanPlanner::Advance(const ScanPlan& plan, WalkState& w) const {
  const ScanPlanSettings& st = settings_;
  const double dt = st.control_period_s;
  const Eigen::Index num_segments = plan.density.size();
  double budget = w.u * dt;
  const double take = std::min(budget, w.start_left);
  w.start_left -= take;
  budget -= take;
  double travel = w.start_left > 0.0 ? 0.0 : st.velocity_max * dt;
  // Along the density until the budget is spent (a zero density is crossed at v_max).
  while (travel > 0.0 && w.y < st.x_end_m - plant::kArrivalTolerance_m) {
    const double rho = DensityAt(plan, w.y, w.seg);
    const double stop = num_segments == 0 ? st.x_end_m : plan.breaks(w.seg + 1);
    const double length = std::min(stop - w.y, travel);
    const double mass = rho * length;
    if (rho > 0.0 && mass >= budget) {
      w.y += budget / rho;
      budget = 0.0;
      break;
    }
    w.y += length;
    budget -= mass;
    travel -= length;
  }
  // A budget left with the travel used up is over-delivered on the way (speed limit).
  if (w.y >= st.x_end_m - plant::kArrivalTolerance_m) {
    w.y = st.x_end_m;
    w.end_left = std::max(0.0, w.end_left - budget);
  }
}

}  // namespace curesim::control
