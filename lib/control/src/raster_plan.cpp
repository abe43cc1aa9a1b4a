// The raster's whole-scan plan: every remaining pass fitted together on the 2-D kernel.
#include "curesim/control/raster_plan.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "curesim/control/plan_nonnegative_qp.hpp"
#include "curesim/plant/physics.hpp"

namespace curesim::control {
namespace {

constexpr double kRowTolerance_m = 1e-9;

// Indices 0, stride, 2 stride, ... of [lo, hi] (inclusive), offsets from lo.
std::vector<Eigen::Index> Strided(Eigen::Index lo, Eigen::Index hi, int stride) {
  std::vector<Eigen::Index> out;
  for (Eigen::Index i = lo; i <= hi; i += std::max(1, stride)) out.push_back(i);
  return out;
}

}  // namespace

// One pass's variables: [w_0 (if planned), rho_first .. rho_last, w_E].
struct PassBlock {
  int pass = 0;
  double p = 0.0;  // local start of the remaining pass
  bool at_end = false;
  int first = 0;
  int num_segments = 0;
  int start_var = -1;
  int seg_var0 = 0;
  int end_var = 0;
  double end_minimum = 0.0;
};

struct RasterScanPlanner::Layout {
  std::vector<PassBlock> blocks;
  int num_vars = 0;
};

double RasterScanPlanner::SquareIntegral(double s, double c, double d0) {
  const double d4 = d0 * d0 * d0 * d0;
  return 0.5 * d4 / (c * c * c) * (c * s / (s * s + c * c) + std::atan(s / c));
}

RasterScanPlanner::RasterScanPlanner(Eigen::VectorXd x, Eigen::VectorXd y,
                                     RasterPlanSettings settings)
    : x_(std::move(x)),
      y_(std::move(y)),
      settings_(std::move(settings)),
      strip_(x_, settings_.scan) {
  const ScanPlanSettings& s = settings_.scan;
  if (settings_.pass_y.empty()) throw std::invalid_argument("RasterScanPlanner: no passes");
  const int segments =
      std::max(1, static_cast<int>(std::lround((s.x_end_m - s.x_start_m) / s.node_spacing_m)));
  grid_ = Eigen::VectorXd::LinSpaced(segments + 1, s.x_start_m, s.x_end_m);

  // Fitted columns and rows; a pass between two rows fits the nearest row.
  const auto [y_lo_it, y_hi_it] =
      std::minmax_element(settings_.pass_y.begin(), settings_.pass_y.end());
  const double y_lo = *y_lo_it;
  const double y_hi = *y_hi_it;
  std::vector<Eigen::Index> columns_in;
  for (Eigen::Index ix = 0; ix < x_.size(); ++ix) {
    if (x_(ix) >= s.x_start_m && x_(ix) <= s.x_end_m) columns_in.push_back(ix);
  }
  std::vector<Eigen::Index> rows_in;
  for (Eigen::Index iy = 0; iy < y_.size(); ++iy) {
    if (y_(iy) >= y_lo - kRowTolerance_m && y_(iy) <= y_hi + kRowTolerance_m) rows_in.push_back(iy);
  }
  if (rows_in.empty()) {
    Eigen::Index nearest = 0;
    (y_.array() - y_lo).abs().minCoeff(&nearest);
    rows_in.push_back(nearest);
  }
  if (columns_in.empty()) throw std::invalid_argument("RasterScanPlanner: no cells along the pass");
  std::vector<Eigen::Index> columns;
  for (const Eigen::Index k :
       Strided(0, static_cast<Eigen::Index>(columns_in.size()) - 1, settings_.column_stride)) {
    columns.push_back(columns_in[static_cast<std::size_t>(k)]);
  }
  std::vector<Eigen::Index> rows;
  for (const Eigen::Index k :
       Strided(0, static_cast<Eigen::Index>(rows_in.size()) - 1, settings_.row_stride)) {
    rows.push_back(rows_in[static_cast<std::size_t>(k)]);
  }
  const Eigen::Index nx = x_.size();
  for (const Eigen::Index iy : rows) {
    for (const Eigen::Index ix : columns) fit_cells_.push_back(iy * nx + ix);
  }
  // Nearest fitted row and column of every cell.
  const auto nearest_of = [](const std::vector<Eigen::Index>& fitted, const Eigen::VectorXd& at,
                             Eigen::Index i) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < fitted.size(); ++k) {
      if (std::abs(at(fitted[k]) - at(i)) < std::abs(at(fitted[best]) - at(i))) best = k;
    }
    return best;
  };
  nearest_fit_.resize(static_cast<std::size_t>(nx * y_.size()));
  for (Eigen::Index iy = 0; iy < y_.size(); ++iy) {
    const std::size_t r = nearest_of(rows, y_, iy);
    for (Eigen::Index ix = 0; ix < nx; ++ix) {
      const std::size_t c = nearest_of(columns, x_, ix);
      nearest_fit_[static_cast<std::size_t>(iy * nx + ix)] =
          static_cast<Eigen::Index>(r * columns.size() + c);
    }
  }

  const double d0 = s.distance_m;
  const auto m = static_cast<Eigen::Index>(fit_cells_.size());
  for (int q = 0; q < passes(); ++q) {
    Eigen::VectorXd c(m);
    Eigen::VectorXd xi(m);
    Eigen::MatrixXd at(m, grid_.size());
    Eigen::MatrixXd sq(m, grid_.size());
    for (Eigen::Index r = 0; r < m; ++r) {
      const Eigen::Index j = fit_cells_[static_cast<std::size_t>(r)];
      const double dy = y_(j / nx) - settings_.pass_y[static_cast<std::size_t>(q)];
      c(r) = std::sqrt(dy * dy + d0 * d0);
      xi(r) = Local(q, x_(j % nx));
      const double scale = d0 * d0 / c(r);
      for (Eigen::Index i = 0; i < grid_.size(); ++i) {
        at(r, i) = scale * std::atan((grid_(i) - xi(r)) / c(r));
        sq(r, i) = SquareIntegral(grid_(i) - xi(r), c(r), d0);
      }
    }
    c_.push_back(std::move(c));
    xi_.push_back(std::move(xi));
    atan_.push_back(std::move(at));
    square_.push_back(std::move(sq));
  }
}

double RasterScanPlanner::Local(int pass, double x) const {
  const ScanPlanSettings& s = settings_.scan;
  return pass % 2 == 0 ? x : s.x_start_m + s.x_end_m - x;
}

double RasterScanPlanner::PreviousAt(const Eigen::VectorXd& packed, int pass, int index) const {
  const int stride = num_grid_segments() + 2;
  if (packed.size() != static_cast<Eigen::Index>(stride) * passes()) return 0.0;
  return std::max(0.0, packed(static_cast<Eigen::Index>(pass) * stride + index));
}

RasterScanPlanner::Layout RasterScanPlanner::MakeLayout(int pass, double xi) const {
  const ScanPlanSettings& st = settings_.scan;
  const int n_grid = num_grid_segments();
  Layout layout;
  int next_var = 0;
  for (int q = pass; q < passes(); ++q) {
    PassBlock b;
    b.pass = q;
    b.p = q == pass ? std::clamp(xi, st.x_start_m, st.x_end_m) : st.x_start_m;
    b.at_end = b.p >= st.x_end_m - strip_.NearEnd();
    b.first = b.at_end ? n_grid : n_grid - 1;
    for (int i = 0; i < n_grid; ++i) {
      if (grid_(i + 1) > b.p + plant::kArrivalTolerance_m) {
        b.first = i;
        break;
      }
    }
    b.num_segments = b.at_end ? 0 : n_grid - b.first;
    const bool at_start = b.p <= st.x_start_m + plant::kArrivalTolerance_m;
    b.start_var = b.at_end || !at_start ? -1 : next_var;
    b.seg_var0 = b.start_var >= 0 ? next_var + 1 : next_var;
    b.end_var = b.seg_var0 + b.num_segments;
    next_var = b.end_var + 1;
    layout.blocks.push_back(b);
  }
  layout.num_vars = next_var;
  return layout;
}

ScanPlan RasterScanPlanner::Current(int pass, double xi, const Eigen::VectorXd& packed) const {
  const Layout layout = MakeLayout(pass, xi);
  const PassBlock& b = layout.blocks.front();
  ScanPlan plan;
  plan.position_m = b.p;
  plan.breaks.resize(b.num_segments + 1);
  plan.breaks(0) = b.num_segments == 0 ? settings_.scan.x_end_m : b.p;
  for (int s = 1; s <= b.num_segments; ++s) plan.breaks(s) = grid_(b.first + s);
  plan.density.resize(b.num_segments);
  for (int s = 0; s < b.num_segments; ++s)
    plan.density(s) = PreviousAt(packed, pass, 1 + b.first + s);
  plan.start_dwell = b.start_var >= 0 ? PreviousAt(packed, pass, 0) : 0.0;
  plan.end_dwell = PreviousAt(packed, pass, num_grid_segments() + 1);
  plan.converged = true;
  return plan;
}

RasterPlan RasterScanPlanner::Fit(int pass, double xi, const Eigen::VectorXd& need,
                                  const Eigen::VectorXd& absorption, const Eigen::VectorXd& dose,
                                  const Eigen::VectorXd& previous_packed,
                                  double amplitude_now) const {
  const ScanPlanSettings& st = settings_.scan;
  const int n_grid = num_grid_segments();
  const int stride = n_grid + 2;
  const bool cold = previous_packed.size() != static_cast<Eigen::Index>(stride) * passes();
  Eigen::VectorXd previous = previous_packed;
  RasterPlan plan;
  const int fixed_point_passes = cold && st.bleach_rate > 0.0 ? 4 : 1;
  for (int iteration = 0; iteration < fixed_point_passes; ++iteration) {
    Layout layout = MakeLayout(pass, xi);
    for (PassBlock& b : layout.blocks) {
      const double arrival =
          b.at_end
              ? amplitude_now
              : std::min(st.amplitude_max, PreviousAt(previous, b.pass, n_grid) * st.velocity_max);
      b.end_minimum = strip_.RampDownExposure(arrival);
    }
    // G, column by column per pass, in time order for the bleaching path.
    const double d0 = st.distance_m;
    const double u_max = st.amplitude_max;
    const double a = st.bleach_rate;
    const auto m = static_cast<Eigen::Index>(fit_cells_.size());
    Eigen::MatrixXd g(m, layout.num_vars);
    Eigen::VectorXd target(m);
    std::vector<Eigen::VectorXd> end_columns(layout.blocks.size(), Eigen::VectorXd(m));
    for (Eigen::Index r = 0; r < m; ++r) {
      const Eigen::Index j = fit_cells_[static_cast<std::size_t>(r)];
      const double eta = std::max(0.0, absorption(j));
      const double root_eta = std::sqrt(eta);
      double dose_so_far = dose(j);
      double t = std::max(0.0, need(j));
      for (std::size_t k = 0; k < layout.blocks.size(); ++k) {
        const PassBlock& b = layout.blocks[k];
        const int q = b.pass;
        const double c = c_[static_cast<std::size_t>(q)](r);
        const double xj = xi_[static_cast<std::size_t>(q)](r);
        const Eigen::MatrixXd& at = atan_[static_cast<std::size_t>(q)];
        const Eigen::MatrixXd& sq = square_[static_cast<std::size_t>(q)];
        const auto kernel = [&](double s) { return d0 * d0 / (s * s + c * c); };
        if (b.start_var >= 0) {
          const double kk = kernel(xj - b.p);
          const double d = eta * u_max * PreviousAt(previous, q, 0) * kk * kk;
          g(r, b.start_var) = root_eta * kk * std::exp(-a * (dose_so_far + 0.5 * d));
          dose_so_far += d;
        }
        double atan_lo = d0 * d0 / c * std::atan((b.p - xj) / c);
        double square_lo = SquareIntegral(b.p - xj, c, d0);
        for (int s = 0; s < b.num_segments; ++s) {
          const int gi = b.first + s + 1;
          const double kint = at(r, gi) - atan_lo;
          const double k2int = sq(r, gi) - square_lo;
          atan_lo = at(r, gi);
          square_lo = sq(r, gi);
          const double rho = PreviousAt(previous, q, 1 + b.first + s);
          const double u = std::min(u_max, rho * st.velocity_max);
          const double d = eta * u * rho * k2int;
          g(r, b.seg_var0 + s) = root_eta * kint * std::exp(-a * (dose_so_far + 0.5 * d));
          dose_so_far += d;
        }
        const double kk = kernel(xj - st.x_end_m);
        const double d =
            eta * u_max * (PreviousAt(previous, q, n_grid + 1) + b.end_minimum) * kk * kk;
        end_columns[k](r) = root_eta * kk * std::exp(-a * (dose_so_far + 0.5 * d));
        dose_so_far += d;
        g(r, b.end_var) = end_columns[k](r);
        t -= b.end_minimum * end_columns[k](r);
      }
      target(r) = t;
    }
    Eigen::MatrixXd h(layout.num_vars, layout.num_vars);
    h.setZero();
    h.selfadjointView<Eigen::Lower>().rankUpdate(g.transpose());
    h = h.selfadjointView<Eigen::Lower>();
    const Eigen::VectorXd f = g.transpose() * target;
    // Smoothing per pass, as on a strip.
    for (const PassBlock& b : layout.blocks) {
      if (b.num_segments > 1 && st.smoothing > 0.0) {
        double mean_diagonal = 0.0;
        for (int s = 0; s < b.num_segments; ++s) mean_diagonal += h(b.seg_var0 + s, b.seg_var0 + s);
        mean_diagonal /= b.num_segments;
        const double lambda = st.smoothing * mean_diagonal;
        const double free_until =
            b.start_var >= 0 ? st.x_start_m + std::numbers::pi * st.distance_m : -1.0;
        for (int s = 0; s + 1 < b.num_segments; ++s) {
          const double break_after = grid_(b.first + s + 1);
          if (break_after < free_until) continue;
          const int i = b.seg_var0 + s;
          h(i, i) += lambda;
          h(i + 1, i + 1) += lambda;
          h(i, i + 1) -= lambda;
          h(i + 1, i) -= lambda;
        }
      }
    }
    h.diagonal().array() += 1e-10 * std::max(h.diagonal().maxCoeff(), 1e-300);
    Eigen::VectorXd warm;
    if (previous.size() == static_cast<Eigen::Index>(stride) * passes()) {
      warm.resize(layout.num_vars);
      for (const PassBlock& b : layout.blocks) {
        if (b.start_var >= 0) warm(b.start_var) = PreviousAt(previous, b.pass, 0);
        for (int s = 0; s < b.num_segments; ++s) {
          warm(b.seg_var0 + s) = PreviousAt(previous, b.pass, 1 + b.first + s);
        }
        warm(b.end_var) = std::max(0.0, PreviousAt(previous, b.pass, n_grid + 1) - b.end_minimum);
      }
    }
    // Cold: every variable starts free (one solve, then the few that leave at zero), rather than
    // Lawson-Hanson's growth from v = 0, one variable and one factorisation at a time.
    if (warm.size() == 0) warm = Eigen::VectorXd::Ones(layout.num_vars);
    const NonNegativeQpSolution solution = SolveNonNegativeQp(h, f, warm);

    plan = RasterPlan{};
    plan.pass = pass;
    plan.iterations = solution.iterations;
    plan.converged = solution.converged;
    const Eigen::VectorXd& v = solution.v;
    plan.packed = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(stride) * passes());
    Eigen::VectorXd fitted = g * v;
    for (std::size_t k = 0; k < layout.blocks.size(); ++k) {
      const PassBlock& b = layout.blocks[k];
      fitted += b.end_minimum * end_columns[k];
      const Eigen::Index o = static_cast<Eigen::Index>(b.pass) * stride;
      plan.packed(o) = b.start_var >= 0 ? v(b.start_var) : 0.0;
      for (int s = 0; s < b.num_segments; ++s) plan.packed(o + 1 + b.first + s) = v(b.seg_var0 + s);
      plan.packed(o + n_grid + 1) = v(b.end_var) + b.end_minimum;
    }
    plan.fit_delivered = std::move(fitted);
    previous = plan.packed;
  }
  plan.current = Current(pass, xi, plan.packed);
  plan.current.iterations = plan.iterations;
  plan.current.converged = plan.converged;
  return plan;
}

}  // namespace curesim::control
