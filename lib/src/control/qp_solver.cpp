#include "curesim/control/qp_solver.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

namespace curesim::control {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// kCholesky is used only if the smallest pivot of H is not too small against its largest diagonal
// entry; otherwise T = L^-T would amplify round-off and the diagonal scaling is the safer choice.
constexpr double kMinPivotRatio = 1e-10;

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The problem in the scaled variables y, z = T y.
struct ScaledProblem {
  Eigen::MatrixXd hessian;   // T' H T
  Eigen::VectorXd gradient;  // T' g
  Eigen::VectorXd lower;     // box of y (infinite when the box is carried by `rows`)
  Eigen::VectorXd upper;
  RowMajorMatrix rows;       // R y <= r: C T, plus the box rows under kCholesky
  Eigen::VectorXd bound;
  Eigen::MatrixXd transform;  // T
  Eigen::MatrixXd inverse;    // T^-1
  int evaluations = 0;
};

double Objective(unsigned n, const double* x, double* grad, void* data) {
  auto& p = *static_cast<ScaledProblem*>(data);
  ++p.evaluations;
  const Eigen::Map<const Eigen::VectorXd> y(x, n);
  const Eigen::VectorXd hy = p.hessian * y;
  if (grad != nullptr) Eigen::Map<Eigen::VectorXd>(grad, n) = hy + p.gradient;
  return 0.5 * y.dot(hy) + p.gradient.dot(y);
}

void Inequalities(unsigned m, double* result, unsigned n, const double* x, double* grad,
                  void* data) {
  const auto& p = *static_cast<const ScaledProblem*>(data);
  const Eigen::Map<const Eigen::VectorXd> y(x, n);
  Eigen::Map<Eigen::VectorXd>(result, m) = p.rows * y - p.bound;
  if (grad != nullptr) Eigen::Map<RowMajorMatrix>(grad, m, n) = p.rows;  // d result_i / d x_j
}

bool IsWellPosed(const QpProblem& q) {
  if (!q.hessian.allFinite() || !q.gradient.allFinite() || !std::isfinite(q.constant) ||
      !q.inequality_matrix.allFinite()) {
    return false;
  }
  for (Eigen::Index r = 0; r < q.num_inequalities(); ++r) {
    // d = +inf is "no constraint"; d = -inf or NaN can never be met.
    if (std::isnan(q.inequality_bound(r)) || q.inequality_bound(r) == -kInfinity) return false;
  }
  for (Eigen::Index j = 0; j < q.num_variables(); ++j) {
    if (!(q.lower(j) <= q.upper(j)) || q.lower(j) == kInfinity || q.upper(j) == -kInfinity) {
      return false;
    }
  }
  return true;
}

Eigen::VectorXd StartPoint(const QpProblem& q, const Eigen::VectorXd& warm_start) {
  const Eigen::Index n = q.num_variables();
  Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
  if (warm_start.size() == n) z = warm_start.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });
  for (Eigen::Index j = 0; j < n; ++j) {
    // Written so that a NaN bound leaves the entry alone instead of propagating.
    if (z(j) < q.lower(j)) z(j) = q.lower(j);
    if (z(j) > q.upper(j)) z(j) = q.upper(j);
  }
  return z;
}

ScaledProblem Scale(const QpProblem& q, QpScaling scaling) {
  const Eigen::Index n = q.num_variables();
  ScaledProblem p;
  p.transform = Eigen::MatrixXd::Identity(n, n);
  p.inverse = Eigen::MatrixXd::Identity(n, n);
  bool box_as_rows = false;

  if (scaling == QpScaling::kCholesky) {
    const Eigen::LLT<Eigen::MatrixXd> llt(q.hessian);
    const double max_diagonal = n > 0 ? q.hessian.diagonal().maxCoeff() : 0.0;
    bool usable = llt.info() == Eigen::Success && max_diagonal > 0.0;
    if (usable) {
      const Eigen::VectorXd pivots = Eigen::MatrixXd(llt.matrixL()).diagonal();
      usable = pivots.minCoeff() * pivots.minCoeff() > kMinPivotRatio * max_diagonal;
    }
    if (usable) {
      p.inverse = llt.matrixU();  // L'
      p.transform = llt.matrixU().solve(Eigen::MatrixXd::Identity(n, n));  // L^-T
      box_as_rows = true;
    } else {
      scaling = QpScaling::kDiagonal;
    }
  }
  if (scaling == QpScaling::kDiagonal) {
    for (Eigen::Index j = 0; j < n; ++j) {
      const double h = q.hessian(j, j);
      const double t = h > 0.0 ? 1.0 / std::sqrt(h) : 1.0;
      p.transform(j, j) = t;
      p.inverse(j, j) = 1.0 / t;
    }
  }

  p.hessian = p.transform.transpose() * q.hessian * p.transform;
  p.hessian = 0.5 * (p.hessian + p.hessian.transpose()).eval();
  p.gradient = p.transform.transpose() * q.gradient;

  std::vector<Eigen::Index> kept;  // rows of C with a finite bound
  for (Eigen::Index r = 0; r < q.num_inequalities(); ++r) {
    if (std::isfinite(q.inequality_bound(r))) kept.push_back(r);
  }
  std::vector<std::pair<Eigen::Index, double>> box_rows;  // (j, +1 upper / -1 lower)
  if (box_as_rows) {
    p.lower = Eigen::VectorXd::Constant(n, -kInfinity);
    p.upper = Eigen::VectorXd::Constant(n, kInfinity);
    for (Eigen::Index j = 0; j < n; ++j) {
      if (std::isfinite(q.upper(j))) box_rows.emplace_back(j, 1.0);
      if (std::isfinite(q.lower(j))) box_rows.emplace_back(j, -1.0);
    }
  } else {
    // T is diagonal and positive here, so the box maps component by component.
    p.lower = q.lower.cwiseProduct(p.inverse.diagonal());
    p.upper = q.upper.cwiseProduct(p.inverse.diagonal());
  }

  const auto m = static_cast<Eigen::Index>(kept.size() + box_rows.size());
  p.rows.resize(m, n);
  p.bound.resize(m);
  Eigen::Index r = 0;
  for (const Eigen::Index k : kept) {
    p.rows.row(r) = q.inequality_matrix.row(k) * p.transform;
    p.bound(r++) = q.inequality_bound(k);
  }
  for (const auto& [j, sign] : box_rows) {
    p.rows.row(r) = sign * p.transform.row(j);
    p.bound(r++) = sign > 0.0 ? q.upper(j) : -q.lower(j);
  }
  return p;
}

// Constraint rows a_k' z <= b_k of the problem in z: finite upper bounds, finite lower bounds, rows
// of C with finite d.
struct ConstraintRows {
  Eigen::MatrixXd a;
  Eigen::VectorXd b;
};

ConstraintRows AllRows(const QpProblem& q) {
  const Eigen::Index n = q.num_variables();
  Eigen::Index m = q.num_inequalities();
  for (Eigen::Index j = 0; j < n; ++j) {
    m += (std::isfinite(q.upper(j)) ? 1 : 0) + (std::isfinite(q.lower(j)) ? 1 : 0);
  }
  ConstraintRows rows;
  rows.a = Eigen::MatrixXd::Zero(m, n);
  rows.b.resize(m);
  Eigen::Index r = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (std::isfinite(q.upper(j))) {
      rows.a(r, j) = 1.0;
      rows.b(r++) = q.upper(j);
    }
    if (std::isfinite(q.lower(j))) {
      rows.a(r, j) = -1.0;
      rows.b(r++) = -q.lower(j);
    }
  }
  for (Eigen::Index k = 0; k < q.num_inequalities(); ++k) {
    if (!std::isfinite(q.inequality_bound(k))) continue;
    rows.a.row(r) = q.inequality_matrix.row(k);
    rows.b(r++) = q.inequality_bound(k);
  }
  rows.a.conservativeResize(r, n);
  rows.b.conservativeResize(r);
  return rows;
}

// Polishing (as OSQP does): take the constraints within kActiveSlack of equality at `z` as the
// working set W, keep a linearly independent subset, and solve the equality-constrained KKT system
//   [H A_W'; A_W 0] [z*; lambda] = [-g; b_W].
// z* is accepted only if it is certified: stationary and on A_W z = b_W to round-off, feasible, and
// lambda >= 0. Those are the KKT conditions of the QP (rows outside W with zero multipliers), which
// are sufficient for a convex QP: z* is then an exact minimiser. Returns false otherwise.
constexpr double kActiveSlack = 1e-7;

bool Polish(const QpProblem& q, const ConstraintRows& rows, const Eigen::VectorXd& z,
            double feasibility_tolerance, Eigen::VectorXd& polished) {
  const Eigen::Index n = q.num_variables();
  const Eigen::VectorXd slack = rows.b - rows.a * z;
  // Independent subset of the active rows by Gram-Schmidt (twice, for stability) against an
  // orthonormal basis of the rows kept so far.
  Eigen::MatrixXd basis(n, n);
  std::vector<Eigen::Index> kept;
  for (Eigen::Index k = 0; k < slack.size() && static_cast<Eigen::Index>(kept.size()) < n; ++k) {
    if (slack(k) > kActiveSlack * (1.0 + std::abs(rows.b(k)))) continue;
    const auto r = static_cast<Eigen::Index>(kept.size());
    Eigen::VectorXd v = rows.a.row(k).transpose();
    const double norm = v.norm();
    for (int pass = 0; pass < 2; ++pass) {
      v -= basis.leftCols(r) * (basis.leftCols(r).transpose() * v);
    }
    if (v.norm() <= 1e-10 * norm) continue;  // dependent on the rows kept
    basis.col(r) = v.normalized();
    kept.push_back(k);
  }
  const auto rank = static_cast<Eigen::Index>(kept.size());
  Eigen::MatrixXd active(rank, n);
  Eigen::VectorXd bound(rank);
  for (Eigen::Index r = 0; r < rank; ++r) {
    active.row(r) = rows.a.row(kept[static_cast<std::size_t>(r)]);
    bound(r) = rows.b(kept[static_cast<std::size_t>(r)]);
  }
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + rank, n + rank);
  kkt.topLeftCorner(n, n) = q.hessian;
  kkt.topRightCorner(n, rank) = active.transpose();
  kkt.bottomLeftCorner(rank, n) = active;
  Eigen::VectorXd rhs(n + rank);
  rhs << -q.gradient, bound;
  // Partial pivoting is enough: a singular or ill-conditioned system shows in the checks below,
  // which together certify the KKT conditions (stationarity, A_W z = b_W, feasibility, lambda >= 0).
  const Eigen::VectorXd solution = kkt.partialPivLu().solve(rhs);
  if (!solution.allFinite()) return false;
  const Eigen::VectorXd candidate = solution.head(n);
  const Eigen::VectorXd multipliers = solution.tail(rank);
  const double scale = 1.0 + q.gradient.lpNorm<Eigen::Infinity>() +
                       q.hessian.lpNorm<Eigen::Infinity>() * candidate.lpNorm<Eigen::Infinity>();
  if (rank > 0 && multipliers.minCoeff() < -1e-10 * scale) return false;
  const double stationarity =
      (q.hessian * candidate + q.gradient + active.transpose() * multipliers)
          .lpNorm<Eigen::Infinity>();
  if (stationarity > 1e-10 * scale) return false;
  if (rank > 0 &&
      (active * candidate - bound).lpNorm<Eigen::Infinity>() > feasibility_tolerance) {
    return false;
  }
  if (q.MaxViolation(candidate) > feasibility_tolerance) return false;
  polished = candidate;
  return true;
}

// A primal active-set method for a strictly convex QP (Nocedal & Wright, Algorithm 16.3), on the
// rows of `rows`, from the feasible point `z`. Each iteration solves the equality-constrained QP of
// the working set W by the range space of H = L L' (`llt`):
//   (A_W H^-1 A_W') lambda = A_W H^-1 (-g) - b_W,   z* = H^-1 (-g - A_W' lambda),
// then steps towards z* until a row outside W blocks (it joins W; it is independent of W because
// the step lies in the null space of A_W), or drops the row of the most negative multiplier when z*
// is reached. Returns false if `z` is infeasible or the iteration cap is hit; the result is only a
// candidate, certified (or not) by Polish.
bool ActiveSetSolve(const QpProblem& q, const ConstraintRows& rows,
                    const Eigen::LLT<Eigen::MatrixXd>& llt, Eigen::VectorXd z,
                    double feasibility_tolerance, Eigen::VectorXd& result) {
  const Eigen::Index n = q.num_variables();
  const Eigen::Index m = rows.b.size();
  Eigen::VectorXd slack = rows.b - rows.a * z;
  if (m > 0 && slack.minCoeff() < -feasibility_tolerance) return false;
  // Initial working set: the active rows, an independent subset (as in Polish).
  std::vector<Eigen::Index> working;
  std::vector<char> in_working(static_cast<std::size_t>(m), 0);
  {
    Eigen::MatrixXd basis(n, n);
    for (Eigen::Index k = 0; k < m && static_cast<Eigen::Index>(working.size()) < n; ++k) {
      if (slack(k) > kActiveSlack * (1.0 + std::abs(rows.b(k)))) continue;
      const auto r = static_cast<Eigen::Index>(working.size());
      Eigen::VectorXd v = rows.a.row(k).transpose();
      const double norm = v.norm();
      for (int pass = 0; pass < 2; ++pass) {
        v -= basis.leftCols(r) * (basis.leftCols(r).transpose() * v);
      }
      if (v.norm() <= 1e-10 * norm) continue;
      basis.col(r) = v.normalized();
      working.push_back(k);
      in_working[static_cast<std::size_t>(k)] = 1;
    }
  }
  const auto lower = llt.matrixL();
  const Eigen::VectorXd w = lower.solve(-q.gradient);  // L^-1 (-g)
  Eigen::MatrixXd y(n, n);                              // L^-1 A_W'
  Eigen::VectorXd lambda, target, step;
  const int max_iterations = static_cast<int>(4 * (n + m)) + 10;
  bool optimal = false;
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    const auto r = static_cast<Eigen::Index>(working.size());
    if (r > 0) {
      Eigen::MatrixXd at(n, r);
      Eigen::VectorXd bw(r);
      for (Eigen::Index i = 0; i < r; ++i) {
        at.col(i) = rows.a.row(working[static_cast<std::size_t>(i)]).transpose();
        bw(i) = rows.b(working[static_cast<std::size_t>(i)]);
      }
      y.leftCols(r) = lower.solve(at);
      // Small sizes: lazy (coefficient-wise) products instead of the blocked GEMM kernels.
      const Eigen::MatrixXd schur = y.leftCols(r).transpose().lazyProduct(y.leftCols(r));
      const Eigen::LLT<Eigen::MatrixXd> schur_llt(schur);
      if (schur_llt.info() != Eigen::Success) return false;
      lambda = schur_llt.solve(y.leftCols(r).transpose() * w - bw);
      target = llt.matrixU().solve(w - y.leftCols(r) * lambda);
    } else {
      lambda.resize(0);
      target = llt.matrixU().solve(w);
    }
    if (!target.allFinite() || !lambda.allFinite()) return false;
    step = target - z;
    const double scale = 1.0 + z.lpNorm<Eigen::Infinity>() + target.lpNorm<Eigen::Infinity>();
    double alpha = 1.0;
    Eigen::Index blocking = -1;
    // With n rows in W (independent), z* is their vertex: no step is left.
    if (r < n && step.lpNorm<Eigen::Infinity>() > 1e-14 * scale) {
      const Eigen::VectorXd change = rows.a * step;
      const double step_norm = step.lpNorm<Eigen::Infinity>();
      for (Eigen::Index k = 0; k < m; ++k) {
        // Rows the step (nearly) runs along cannot block it: that is round-off of a row dependent
        // on W, and adding it would make W singular.
        if (in_working[static_cast<std::size_t>(k)] ||
            change(k) <= 1e-12 * step_norm * rows.a.row(k).lpNorm<1>()) {
          continue;
        }
        const double room = std::max(0.0, rows.b(k) - rows.a.row(k).dot(z));
        if (room < alpha * change(k)) {
          alpha = room / change(k);
          blocking = k;
        }
      }
    }
    if (blocking >= 0) {
      z += alpha * step;
      working.push_back(blocking);
      in_working[static_cast<std::size_t>(blocking)] = 1;
      continue;
    }
    z = target;
    Eigen::Index drop = 0;
    if (r == 0 || lambda.minCoeff(&drop) >= 0.0) {
      // Certify as Polish does: stationarity and A_W z = b_W to round-off, feasibility.
      const double check_scale = 1.0 + q.gradient.lpNorm<Eigen::Infinity>() +
                                 q.hessian.lpNorm<Eigen::Infinity>() * z.lpNorm<Eigen::Infinity>();
      Eigen::VectorXd residual = q.hessian * z + q.gradient;
      for (Eigen::Index i = 0; i < r; ++i) {
        const Eigen::Index k = working[static_cast<std::size_t>(i)];
        residual += lambda(i) * rows.a.row(k).transpose();
        if (std::abs(rows.a.row(k).dot(z) - rows.b(k)) > feasibility_tolerance) return false;
      }
      if (residual.lpNorm<Eigen::Infinity>() > 1e-10 * check_scale) return false;
      if (q.MaxViolation(z) > feasibility_tolerance) return false;
      optimal = true;
      break;
    }
    in_working[static_cast<std::size_t>(working[static_cast<std::size_t>(drop)])] = 0;
    working.erase(working.begin() + drop);
  }
  if (!optimal) return false;
  result = z;
  return true;
}

void Finish(const QpProblem& q, const QpSolverOptions& options, QpSolution& s) {
  for (Eigen::Index j = 0; j < s.z.size(); ++j) {
    // Clip round-off (the box may be carried by rows of the scaled problem).
    if (s.z(j) < q.lower(j)) s.z(j) = q.lower(j);
    if (s.z(j) > q.upper(j)) s.z(j) = q.upper(j);
  }
  s.cost = q.Cost(s.z);
  s.max_violation = q.MaxViolation(s.z);
  s.feasible = s.max_violation <= options.feasibility_tolerance;
  const bool nlopt_success =
      s.nlopt_status >= NLOPT_SUCCESS && s.nlopt_status <= NLOPT_XTOL_REACHED;
  s.converged = s.feasible && std::isfinite(s.cost) && (s.polished || nlopt_success);
}

struct OptimizerDeleter {
  void operator()(nlopt_opt opt) const { nlopt_destroy(opt); }
};

}  // namespace

QpSolution SolveQp(const QpProblem& problem, const Eigen::VectorXd& warm_start,
                   const QpSolverOptions& options) {
  if (!problem.HasConsistentShape()) {
    throw std::invalid_argument("SolveQp: the dimensions of the QpProblem disagree");
  }
  QpSolution solution;
  solution.z = StartPoint(problem, warm_start);
  const Eigen::Index n = problem.num_variables();

  if (!IsWellPosed(problem)) {
    solution.nlopt_status = NLOPT_INVALID_ARGS;
    Finish(problem, options, solution);
    solution.converged = false;
    return solution;
  }
  if (n == 0) {
    solution.nlopt_status = NLOPT_SUCCESS;
    Finish(problem, options, solution);
    return solution;
  }

  const ConstraintRows rows = options.polish ? AllRows(problem) : ConstraintRows{};
  if (options.polish && options.active_set) {
    // A strictly convex QP: the exact active-set solve, which certifies its result as Polish
    // does, replaces SLSQP. From the warm start (whose own polish is its first iteration), else
    // from 0 clipped into the box.
    const Eigen::LLT<Eigen::MatrixXd> llt(problem.hessian);
    const double max_diagonal = problem.hessian.diagonal().maxCoeff();
    bool usable = llt.info() == Eigen::Success && max_diagonal > 0.0;
    if (usable) {
      const double pivot = llt.matrixLLT().diagonal().minCoeff();
      usable = pivot * pivot > kMinPivotRatio * max_diagonal;
    }
    if (usable) {
      const Eigen::VectorXd origin = StartPoint(problem, Eigen::VectorXd());
      const Eigen::VectorXd* const starts[] = {&solution.z, &origin};
      for (const Eigen::VectorXd* start : starts) {
        Eigen::VectorXd candidate;
        if (ActiveSetSolve(problem, rows, llt, *start, options.feasibility_tolerance, candidate)) {
          solution.z = candidate;
          solution.polished = true;
          solution.nlopt_status = NLOPT_SUCCESS;
          Finish(problem, options, solution);
          return solution;
        }
      }
    }
  }
  if (options.polish) {
    Eigen::VectorXd polished;
    if (Polish(problem, rows, solution.z, options.feasibility_tolerance, polished)) {
      // The warm start's active set is already optimal: no SLSQP iteration is needed.
      solution.z = polished;
      solution.polished = true;
      solution.nlopt_status = NLOPT_SUCCESS;
      Finish(problem, options, solution);
      return solution;
    }
  }

  ScaledProblem scaled = Scale(problem, options.scaling);
  std::unique_ptr<nlopt_opt_s, OptimizerDeleter> opt(
      nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(n)));
  if (!opt) {
    solution.nlopt_status = NLOPT_OUT_OF_MEMORY;
    Finish(problem, options, solution);
    return solution;
  }
  nlopt_set_min_objective(opt.get(), Objective, &scaled);
  nlopt_set_lower_bounds(opt.get(), scaled.lower.data());
  nlopt_set_upper_bounds(opt.get(), scaled.upper.data());
  if (scaled.rows.rows() > 0) {
    const std::vector<double> tolerance(static_cast<std::size_t>(scaled.rows.rows()),
                                        options.feasibility_tolerance);
    nlopt_add_inequality_mconstraint(opt.get(), static_cast<unsigned>(scaled.rows.rows()),
                                     Inequalities, &scaled, tolerance.data());
  }
  nlopt_set_ftol_rel(opt.get(), options.cost_relative_tolerance);
  nlopt_set_ftol_abs(opt.get(), options.cost_absolute_tolerance);
  nlopt_set_xtol_rel(opt.get(), options.step_relative_tolerance);
  nlopt_set_xtol_abs1(opt.get(), options.step_absolute_tolerance);
  nlopt_set_maxeval(opt.get(), options.max_iterations);

  // NLopt returns in `y` the best point it has seen (the best feasible one if any was feasible).
  Eigen::VectorXd y = scaled.inverse * solution.z;
  y = y.cwiseMax(scaled.lower).cwiseMin(scaled.upper);
  double minimum = kInfinity;
  solution.nlopt_status = nlopt_optimize(opt.get(), y.data(), &minimum);
  solution.iterations = scaled.evaluations;
  if (y.allFinite()) solution.z = scaled.transform * y;
  if (options.polish && solution.z.allFinite()) {
    Eigen::VectorXd polished;
    if (Polish(problem, rows, solution.z, options.feasibility_tolerance, polished)) {
      solution.z = polished;
      solution.polished = true;
    }
  }
  Finish(problem, options, solution);
  return solution;
}

const char* NloptStatusName(int nlopt_status) {
  switch (nlopt_status) {
    case NLOPT_FAILURE: return "NLOPT_FAILURE";
    case NLOPT_INVALID_ARGS: return "NLOPT_INVALID_ARGS";
    case NLOPT_OUT_OF_MEMORY: return "NLOPT_OUT_OF_MEMORY";
    case NLOPT_ROUNDOFF_LIMITED: return "NLOPT_ROUNDOFF_LIMITED";
    case NLOPT_FORCED_STOP: return "NLOPT_FORCED_STOP";
    case NLOPT_SUCCESS: return "NLOPT_SUCCESS";
    case NLOPT_STOPVAL_REACHED: return "NLOPT_STOPVAL_REACHED";
    case NLOPT_FTOL_REACHED: return "NLOPT_FTOL_REACHED";
    case NLOPT_XTOL_REACHED: return "NLOPT_XTOL_REACHED";
    case NLOPT_MAXEVAL_REACHED: return "NLOPT_MAXEVAL_REACHED";
    case NLOPT_MAXTIME_REACHED: return "NLOPT_MAXTIME_REACHED";
    default: return "unknown";
  }
}

}  // namespace curesim::control
