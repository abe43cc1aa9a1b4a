// Total-variation fusion of the per-cell absorption estimates (see the header).
#include "curesim/estimation/absorption_fusion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

namespace curesim::estimation {

Eigen::VectorXd TridiagonalInverseDiagonal(const Eigen::VectorXd& diagonal,
                                           const Eigen::VectorXd& off) {
  // Schur complements from either end: (A^-1)_jj = 1 / (forward_j + backward_j - a_j). The two
  // recurrences in one loop, so that their chains of divisions run side by side.
  const Eigen::Index n = diagonal.size();
  Eigen::VectorXd forward(n), backward(n);
  forward[0] = diagonal[0];
  backward[n - 1] = diagonal[n - 1];
  for (Eigen::Index j = 1; j < n; ++j) {
    forward[j] = diagonal[j] - off[j - 1] * off[j - 1] / forward[j - 1];
    const Eigen::Index b = n - 1 - j;
    backward[b] = diagonal[b] - off[b] * off[b] / backward[b + 1];
  }
  forward = (forward + backward - diagonal).cwiseInverse();  // coefficient-wise, in place
  return forward;
}

namespace {

// One breakpoint of the piecewise-linear derivative F'(b) = a b + c of the forward pass: crossing
// `at` from left to right adds (slope, intercept) to (a, c).
struct Knot {
  double at, slope, intercept;
};

// The buffers of one minimisation, kept between the chains of a panel.
struct DpWorkspace {
  std::vector<Knot> knots;
  std::vector<double> lo, hi;
};

// The exact minimiser of sum_j w_j (l_j - y_j)^2 / 2 + lambda sum_j |l_(j+1) - l_j| by dynamic
// programming (Johnson, "A dynamic programming algorithm for the fused lasso", 2013), O(N).
// Forward: F_1(b) = w_1 (b - y_1)^2 / 2 and F_(j+1)(b) = w_(j+1) (b - y_(j+1))^2 / 2 +
// min_a [F_j(a) + lambda |b - a|], whose derivative is F_j' clamped to [-lambda, lambda]; the clamp
// points lo_j, hi_j are where F_j' = -lambda, +lambda. Backward: l_N minimises F_N and
// l_j = clamp(l_(j+1), lo_j, hi_j). F_j' is increasing with slopes >= w_j > 0, kept as its two
// tails and the knots between them, in a buffer that grows at both ends. y, w and l hold n >= 1
// values each.
void MinimiseTotalVariation(const double* y, const double* w, Eigen::Index n, double lambda,
                            double* l, DpWorkspace& workspace) {
  std::vector<Knot>& knots = workspace.knots;
  if (knots.size() < 2 * static_cast<std::size_t>(n) + 2) {
    knots.resize(2 * static_cast<std::size_t>(n) + 2);
  }
  if (workspace.lo.size() < static_cast<std::size_t>(n)) {
    workspace.lo.resize(n);
    workspace.hi.resize(n);
  }
  double* lo = workspace.lo.data();
  double* hi = workspace.hi.data();
  std::size_t front = n + 1, back = n + 1;  // knots[front, back)
  double left_a = w[0], left_c = -w[0] * y[0], right_a = left_a, right_c = left_c;
  // Where F' = target, walking in from the left tail; the knots passed are dropped.
  auto cross_from_left = [&](double target, double& a, double& c) {
    a = left_a;
    c = left_c;
    while (front < back && a * knots[front].at + c <= target) {
      a += knots[front].slope;
      c += knots[front].intercept;
      ++front;
    }
    return (target - c) / a;
  };
  for (Eigen::Index j = 0; j + 1 < n; ++j) {
    double a = 0.0, c = 0.0;
    lo[j] = cross_from_left(-lambda, a, c);
    knots[--front] = {lo[j], a, c + lambda};
    left_a = 0.0;
    left_c = -lambda;
    a = right_a;
    c = right_c;
    while (front < back && a * knots[back - 1].at + c >= lambda) {
      --back;
      a -= knots[back].slope;
      c -= knots[back].intercept;
    }
    hi[j] = (lambda - c) / a;
    knots[back++] = {hi[j], -a, lambda - c};
    right_a = 0.0;
    right_c = lambda;
    // Add cell j+1's own term to every piece (the tails; knots hold differences).
    left_a += w[j + 1];
    left_c -= w[j + 1] * y[j + 1];
    right_a += w[j + 1];
    right_c -= w[j + 1] * y[j + 1];
  }
  double a = 0.0, c = 0.0;
  l[n - 1] = cross_from_left(0.0, a, c);
  for (Eigen::Index j = n - 2; j >= 0; --j) l[j] = std::clamp(l[j + 1], lo[j], hi[j]);
}

Eigen::VectorXd MinimiseTotalVariation(const Eigen::VectorXd& y, const Eigen::VectorXd& w,
                                       double lambda) {
  DpWorkspace workspace;
  Eigen::VectorXd l(y.size());
  MinimiseTotalVariation(y.data(), w.data(), y.size(), lambda, l.data(), workspace);
  return l;
}

}  // namespace

FusedAbsorption FuseAbsorption(Eigen::Ref<const Eigen::VectorXd> local,
                               Eigen::Ref<const Eigen::VectorXd> local_variance, double lambda) {
  const Eigen::Index n = local.size();
  if (local_variance.size() != n || n == 0) {
    throw std::logic_error("absorption fusion: estimates and variances differ in size");
  }
  if (lambda <= 0.0 || n == 1) return {local, local_variance};

  Eigen::VectorXd precision = local.array().square() / local_variance.array();
  const Eigen::VectorXd l = MinimiseTotalVariation(local.array().log(), precision, lambda);

  // The variance: the inverse of precision + lambda D^T W D, W = diag(1 / max(|d_j|, corner)):
  // the Gaussian majoriser of the prior at the solution (the reweighted least-squares matrix).
  Eigen::VectorXd diagonal = std::move(precision), off(n - 1);
  for (Eigen::Index j = 0; j + 1 < n; ++j) {
    const double w = lambda / std::max(std::abs(l[j + 1] - l[j]), kFlatCorner);
    diagonal[j] += w;
    diagonal[j + 1] += w;
    off[j] = -w;
  }
  FusedAbsorption fused;
  fused.absorption = l.array().exp();
  fused.variance = TridiagonalInverseDiagonal(diagonal, off)
                       .cwiseProduct(fused.absorption.cwiseProduct(fused.absorption));
  return fused;
}

namespace {

// A maximal run of fused cells along a row (stride 1) or a column (stride = columns), of two or
// more cells: a 1-D chain of the grid graph.
struct Chain {
  Eigen::Index start = 0, stride = 1, length = 0;
  Eigen::Index At(Eigen::Index k) const { return start + k * stride; }
};

// The chains of `lines` lines of `along` cells, cell k of line i at i * line_stride + k * stride;
// `in_chain` marks their cells.
std::vector<Chain> FindChains(const FusionGrid& grid, Eigen::Index lines, Eigen::Index along,
                              Eigen::Index line_stride, Eigen::Index stride,
                              std::vector<bool>& in_chain) {
  std::vector<Chain> chains;
  for (Eigen::Index i = 0; i < lines; ++i) {
    Eigen::Index k = 0;
    while (k < along) {
      if (!grid.member[i * line_stride + k * stride]) {
        ++k;
        continue;
      }
      const Eigen::Index first = k;
      while (k < along && grid.member[i * line_stride + k * stride]) ++k;
      if (k - first < 2) continue;
      const Chain chain{i * line_stride + first * stride, stride, k - first};
      for (Eigen::Index m = 0; m < chain.length; ++m) in_chain[chain.At(m)] = true;
      chains.push_back(chain);
    }
  }
  return chains;
}

// Gathers a chain's values into contiguous buffers and scatters the result back.
struct ChainBuffers {
  std::vector<double> y, w, l;
  DpWorkspace dp;
  void Resize(Eigen::Index n) {
    if (y.size() < static_cast<std::size_t>(n)) {
      y.resize(n);
      w.resize(n);
      l.resize(n);
    }
  }
};

// The fused cells outside every chain of `in_chain`.
std::vector<Eigen::Index> LoneCells(const std::vector<bool>& member,
                                    const std::vector<bool>& in_chain) {
  std::vector<Eigen::Index> lone;
  for (std::size_t j = 0; j < member.size(); ++j) {
    if (member[j] && !in_chain[j]) lone.push_back(static_cast<Eigen::Index>(j));
  }
  return lone;
}

// The 1-D DP on every chain: `out` = argmin over each chain of sum w (out - target)^2 / 2 +
// lambda TV; the `lone` cells, outside the chains, get `target`.
void SolveChains(const std::vector<Chain>& chains, const std::vector<Eigen::Index>& lone,
                 const Eigen::VectorXd& target, const Eigen::VectorXd& weight, double lambda,
                 ChainBuffers& buffers, Eigen::VectorXd& out) {
  for (const Eigen::Index j : lone) out[j] = target[j];
  for (const Chain& chain : chains) {
    buffers.Resize(chain.length);
    for (Eigen::Index k = 0; k < chain.length; ++k) {
      buffers.y[k] = target[chain.At(k)];
      buffers.w[k] = weight[chain.At(k)];
    }
    MinimiseTotalVariation(buffers.y.data(), buffers.w.data(), chain.length, lambda,
                           buffers.l.data(), buffers.dp);
    for (Eigen::Index k = 0; k < chain.length; ++k) out[chain.At(k)] = buffers.l[k];
  }
}

// Diagonal of the inverse of a chain's majoriser, precision + lambda D^T diag(1 / max(|d*|,
// corner)) D, at the minimiser `l`, into `variance` at the chain's cells.
void ChainVariance(const Chain& chain, const Eigen::VectorXd& precision, const Eigen::VectorXd& l,
                   double lambda, Eigen::VectorXd& variance) {
  const Eigen::Index n = chain.length;
  Eigen::VectorXd diagonal(n), off(n - 1);
  for (Eigen::Index k = 0; k < n; ++k) diagonal[k] = precision[chain.At(k)];
  for (Eigen::Index k = 0; k + 1 < n; ++k) {
    const double w = lambda / std::max(std::abs(l[chain.At(k + 1)] - l[chain.At(k)]), kFlatCorner);
    diagonal[k] += w;
    diagonal[k + 1] += w;
    off[k] = -w;
  }
  const Eigen::VectorXd v = TridiagonalInverseDiagonal(diagonal, off);
  for (Eigen::Index k = 0; k < n; ++k) variance[chain.At(k)] = v[k];
}

// Each chain fused on its own by the 1-D fusion, where the chains do not meet.
void FuseSeparateChains(const std::vector<Chain>& chains, const Eigen::VectorXd& local,
                        const Eigen::VectorXd& local_variance, double lambda, GridFusion& out) {
  for (const Chain& chain : chains) {
    Eigen::VectorXd eta(chain.length), variance(chain.length);
    for (Eigen::Index k = 0; k < chain.length; ++k) {
      eta[k] = local[chain.At(k)];
      variance[k] = local_variance[chain.At(k)];
    }
    const FusedAbsorption fused = FuseAbsorption(eta, variance, lambda);
    for (Eigen::Index k = 0; k < chain.length; ++k) {
      out.fused.absorption[chain.At(k)] = fused.absorption[k];
      out.fused.variance[chain.At(k)] = fused.variance[k];
    }
  }
}

}  // namespace

GridFusion FuseAbsorptionOnGrid(const Eigen::VectorXd& local, const Eigen::VectorXd& local_variance,
                                const FusionGrid& grid, double lambda,
                                const GridFusionOptions& options, const GridFusionIterate* start) {
  const Eigen::Index n = grid.columns * grid.rows;
  if (local.size() != n || local_variance.size() != n ||
      grid.member.size() != static_cast<std::size_t>(n)) {
    throw std::logic_error("absorption fusion: the grid, estimates and variances differ in size");
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  GridFusion out;
  out.fused = {local, local_variance};
  out.iterate = {Eigen::VectorXd::Constant(n, nan), Eigen::VectorXd::Constant(n, nan)};
  std::vector<bool> in_row(n, false), in_column(n, false);
  const std::vector<Chain> rows =
      lambda > 0.0 ? FindChains(grid, grid.rows, grid.columns, grid.columns, 1, in_row)
                   : std::vector<Chain>{};
  const std::vector<Chain> columns =
      lambda > 0.0 ? FindChains(grid, grid.columns, grid.rows, 1, grid.columns, in_column)
                   : std::vector<Chain>{};
  bool meet = false;
  for (Eigen::Index j = 0; j < n && !meet; ++j) meet = in_row[j] && in_column[j];

  if (!meet) {
    FuseSeparateChains(rows, local, local_variance, lambda, out);
    FuseSeparateChains(columns, local, local_variance, lambda, out);
    for (Eigen::Index j = 0; j < n; ++j) {
      if (!grid.member[j]) continue;
      out.iterate.log_absorption[j] = std::log(out.fused.absorption[j]);
      out.iterate.dual[j] = 0.0;
    }
    return out;
  }

  // ADMM over the fused cells (the others are carried along and ignored).
  const double rho = options.penalty;
  Eigen::VectorXd y = Eigen::VectorXd::Zero(n), precision = Eigen::VectorXd::Ones(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (!grid.member[j]) continue;
    y[j] = std::log(local[j]);
    precision[j] = local[j] * local[j] / local_variance[j];
  }
  const Eigen::VectorXd weight = precision * (0.5 + rho);
  Eigen::VectorXd u = y, v = y, z = Eigen::VectorXd::Zero(n);
  const bool warm =
      start != nullptr && start->log_absorption.size() == n && start->dual.size() == n;
  for (Eigen::Index j = 0; warm && j < n; ++j) {
    if (grid.member[j] && std::isfinite(start->log_absorption[j]) &&
        std::isfinite(start->dual[j])) {
      v[j] = start->log_absorption[j];
      z[j] = start->dual[j];
    }
  }
  ChainBuffers buffers;
  const std::vector<Eigen::Index> lone_in_rows = LoneCells(grid.member, in_row);
  const std::vector<Eigen::Index> lone_in_columns = LoneCells(grid.member, in_column);
  const double alpha = options.relaxation;
  // v's next iterate goes to v_next, swapped with v once the residuals are taken (no copy of the
  // previous v); the cells not fused are never written, in either.
  Eigen::VectorXd target(n), v_next = v, relaxed(n);
  out.status = GridFusionStatus::kIterationLimit;
  for (int iteration = 1; iteration <= options.max_iterations; ++iteration) {
    // u: the rows' half, given v and z.
    for (Eigen::Index j = 0; j < n; ++j) {
      target[j] = (0.5 * y[j] + rho * (v[j] - z[j])) / (0.5 + rho);
    }
    SolveChains(rows, lone_in_rows, target, weight, lambda, buffers, u);
    // v: the columns' half, given the relaxed u and z.
    for (Eigen::Index j = 0; j < n; ++j) {
      relaxed[j] = alpha * u[j] + (1.0 - alpha) * v[j];
      target[j] = (0.5 * y[j] + rho * (relaxed[j] + z[j])) / (0.5 + rho);
    }
    SolveChains(columns, lone_in_columns, target, weight, lambda, buffers, v_next);
    // z, and the residuals: u - v, and v's change.
    double primal = 0.0, change = 0.0;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (!grid.member[j]) continue;
      z[j] += relaxed[j] - v_next[j];
      primal = std::max(primal, std::abs(u[j] - v_next[j]));
      change = std::max(change, std::abs(v_next[j] - v[j]));
    }
    v.swap(v_next);
    out.iterations = iteration;
    out.residual = std::max(primal, change);
    if (out.residual <= options.tolerance) {
      out.status = GridFusionStatus::kConverged;
      break;
    }
  }
  const Eigen::VectorXd l = 0.5 * (u + v);

  // The variance on each cell's cross of chains (see the header).
  Eigen::VectorXd row_variance = precision.cwiseInverse();
  Eigen::VectorXd column_variance = row_variance;
  for (const Chain& chain : rows) ChainVariance(chain, precision, l, lambda, row_variance);
  for (const Chain& chain : columns) ChainVariance(chain, precision, l, lambda, column_variance);
  for (Eigen::Index j = 0; j < n; ++j) {
    if (!grid.member[j]) continue;
    out.iterate.log_absorption[j] = v[j];
    out.iterate.dual[j] = z[j];
    if (!in_row[j] && !in_column[j]) continue;  // no neighbours: its own estimate
    const double variance =
        in_row[j] && in_column[j]
            ? 1.0 / (1.0 / row_variance[j] + 1.0 / column_variance[j] - precision[j])
            : (in_row[j] ? row_variance[j] : column_variance[j]);
    const double eta = std::exp(l[j]);
    out.fused.absorption[j] = eta;
    out.fused.variance[j] = variance * (eta * eta);
  }
  return out;
}

}  // namespace curesim::estimation
