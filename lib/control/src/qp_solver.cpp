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
  RowMajorMatrix rows;  // R y <= r: C T, plus the box rows under kCholesky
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
  if (warm_start.size() == n)
    z = warm_start.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });
  for (Eigen::Index j = 0; j < n; ++j) {
    // Written so that a NaN bound leaves the entry alone instead of propagating.
    if (z(j) < q.lower(j)) z(j) = q.lower(j);
    if (z(j) > q.upper(j)) z(j) = q.upper(j);
  }
  return z;
}

// H = L L' with its smallest pivot not too small against its largest diagonal entry (n >= 1).
bool IsSafelyPositiveDefinite(const Eigen::MatrixXd& hessian,
                              const Eigen::LLT<Eigen::MatrixXd>& llt) {
  const double max_diagonal = hessian.diagonal().maxCoeff();
  if (llt.info() != Eigen::Success || !(max_diagonal > 0.0)) return false;
  const double pivot = llt.matrixLLT().diagonal().minCoeff();
  return pivot * pivot > kMinPivotRatio * max_diagonal;
}

ScaledProblem Scale(const QpProblem& q, QpScaling scaling) {
  const Eigen::Index n = q.num_variables();
  ScaledProblem p;
  p.transform = Eigen::MatrixXd::Identity(n, n);
  p.inverse = Eigen::MatrixXd::Identity(n, n);
  bool box_as_rows = false;

  if (scaling == QpScaling::kCholesky) {
    const Eigen::LLT<Eigen::MatrixXd> llt(q.hessian);
    if (IsSafelyPositiveDefinite(q.hessian, llt)) {
      p.inverse = llt.matrixU();                                           // L'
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
  Eigen::Index m = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    m += (std::isfinite(q.upper(j)) ? 1 : 0) + (std::isfinite(q.lower(j)) ? 1 : 0);
  }
  for (Eigen::Index k = 0; k < q.num_inequalities(); ++k) {
    m += std::isfinite(q.inequality_bound(k)) ? 1 : 0;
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
  return rows;
}

// Constraints within kActiveSlack (1 + |b_k|) of equality are taken as active.
constexpr double kActiveSlack = 1e-7;

// Scratch storage of IndependentActiveRows for n variables.
struct GramSchmidtWorkspace {
  explicit GramSchmidtWorkspace(Eigen::Index n) : basis(n, n), v(n), coefficients(n) {}
  Eigen::MatrixXd basis;  // orthonormal basis of the rows kept so far, in its leading columns
  Eigen::VectorXd v;
  Eigen::VectorXd coefficients;
};

// The active rows at `slack` (= b - A z), a linearly independent subset of at most n of them, in
// order, into `kept`: Gram-Schmidt (twice, for stability) against the rows kept so far.
void IndependentActiveRows(const ConstraintRows& rows, const Eigen::VectorXd& slack,
                           GramSchmidtWorkspace& ws, std::vector<Eigen::Index>& kept) {
  const Eigen::Index n = rows.a.cols();
  kept.clear();
  for (Eigen::Index k = 0; k < slack.size() && static_cast<Eigen::Index>(kept.size()) < n; ++k) {
    if (slack(k) > kActiveSlack * (1.0 + std::abs(rows.b(k)))) continue;
    const auto r = static_cast<Eigen::Index>(kept.size());
    const auto basis = ws.basis.leftCols(r);
    auto coefficients = ws.coefficients.head(r);
    ws.v = rows.a.row(k).transpose();
    const double norm = ws.v.norm();
    for (int pass = 0; pass < 2; ++pass) {
      coefficients.noalias() = basis.transpose() * ws.v;
      ws.v.noalias() -= basis * coefficients;
    }
    if (ws.v.norm() <= 1e-10 * norm) continue;  // dependent on the rows kept
    ws.basis.col(r) = ws.v / ws.v.norm();
    kept.push_back(k);
  }
}

// The KKT conditions of the QP at `z`, with multipliers `lambda` on the rows `working` and zero on
// the others: lambda >= 0, stationarity H z + g + A_W' lambda = 0 and A_W z = b_W to round-off, and
// feasibility. They are sufficient for a convex QP: `z` is then an exact minimiser.
bool IsCertifiedMinimiser(const QpProblem& q, const ConstraintRows& rows,
                          const std::vector<Eigen::Index>& working,
                          const Eigen::Ref<const Eigen::VectorXd>& lambda, const Eigen::VectorXd& z,
                          double feasibility_tolerance) {
  const double scale = 1.0 + q.gradient.lpNorm<Eigen::Infinity>() +
                       q.hessian.lpNorm<Eigen::Infinity>() * z.lpNorm<Eigen::Infinity>();
  if (!working.empty() && lambda.minCoeff() < -1e-10 * scale) return false;
  Eigen::VectorXd residual = q.hessian * z + q.gradient;
  for (std::size_t i = 0; i < working.size(); ++i) {
    const Eigen::Index k = working[i];
    residual += lambda(static_cast<Eigen::Index>(i)) * rows.a.row(k).transpose();
    if (std::abs(rows.a.row(k).dot(z) - rows.b(k)) > feasibility_tolerance) return false;
  }
  if (residual.lpNorm<Eigen::Infinity>() > 1e-10 * scale) return false;
  return q.MaxViolation(z) <= feasibility_tolerance;
}

// Polishing (as OSQP does): take the active constraints at `z` as the working set W (an
// independent subset) and solve the equality-constrained KKT system
//   [H A_W'; A_W 0] [z*; lambda] = [-g; b_W].
// z* is accepted only if it is certified: stationary and on A_W z = b_W to round-off, feasible, and
// lambda >= 0. Those are the KKT conditions of the QP (rows outside W with zero multipliers), which
// are sufficient for a convex QP: z* is then an exact minimiser. Returns false otherwise.
bool Polish(const QpProblem& q, const ConstraintRows& rows, const Eigen::VectorXd& z,
            double feasibility_tolerance, Eigen::VectorXd& polished) {
  const Eigen::Index n = q.num_variables();
  const Eigen::VectorXd slack = rows.b - rows.a * z;
  GramSchmidtWorkspace gram_schmidt(n);
  std::vector<Eigen::Index> kept;
  IndependentActiveRows(rows, slack, gram_schmidt, kept);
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
  // Partial pivoting is enough: a singular or ill-conditioned system fails the certification.
  const Eigen::VectorXd solution = kkt.partialPivLu().solve(rhs);
  if (!solution.allFinite()) return false;
  const Eigen::VectorXd candidate = solution.head(n);
  if (!IsCertifiedMinimiser(q, rows, kept, solution.tail(rank), candidate, feasibility_tolerance)) {
    return false;
  }
  polished = candidate;
  return true;
}

// Storage of ActiveSetSolve for n variables and m rows, sized once per SolveQp and shared by its
// starts, so that the iterations allocate nothing. W = (W_0, ..., W_(r-1)) is the working set.
struct ActiveSetWorkspace {
  explicit ActiveSetWorkspace(const ConstraintRows& rows)
      : n(rows.a.cols()),
        row_l1_norm(rows.a.rowwise().lpNorm<1>()),
        z(n),
        target(n),
        step(n),
        w(n),
        slack(rows.b.size()),
        change(rows.b.size()),
        y(n, n),
        bound(n),
        schur(n, n),
        lambda(n),
        gram_schmidt(n),
        in_working(static_cast<std::size_t>(rows.b.size()), 0) {
    initial.reserve(static_cast<std::size_t>(n));
    working.reserve(static_cast<std::size_t>(n));
  }
  Eigen::Index n;
  Eigen::VectorXd row_l1_norm;  // ||a_k||_1
  Eigen::VectorXd z, target, step, w;
  Eigen::VectorXd slack, change;  // per row
  Eigen::MatrixXd y;              // column i: L^-1 a_(W_i)
  Eigen::VectorXd bound;          // entry i: b_(W_i)
  Eigen::MatrixXd schur;          // leading r x r block: Y' Y = A_W H^-1 A_W' (lower triangle)
  Eigen::VectorXd lambda;
  GramSchmidtWorkspace gram_schmidt;
  std::vector<Eigen::Index> initial;  // the active rows at the start, an independent subset
  std::vector<Eigen::Index> working;
  std::vector<char> in_working;
};

// Appends row k to the working set.
void AddToWorkingSet(const ConstraintRows& rows, const Eigen::LLT<Eigen::MatrixXd>& llt,
                     Eigen::Index k, ActiveSetWorkspace& ws) {
  const auto r = static_cast<Eigen::Index>(ws.working.size());
  ws.y.col(r) = rows.a.row(k).transpose();
  llt.matrixL().solveInPlace(ws.y.col(r));
  ws.bound(r) = rows.b(k);
  ws.working.push_back(k);
  ws.in_working[static_cast<std::size_t>(k)] = 1;
}

// Removes the i-th member of the working set, keeping the order of the others.
void DropFromWorkingSet(Eigen::Index i, ActiveSetWorkspace& ws) {
  const auto r = static_cast<Eigen::Index>(ws.working.size());
  for (Eigen::Index c = i; c + 1 < r; ++c) {
    ws.y.col(c) = ws.y.col(c + 1);
    ws.bound(c) = ws.bound(c + 1);
  }
  ws.in_working[static_cast<std::size_t>(ws.working[static_cast<std::size_t>(i)])] = 0;
  ws.working.erase(ws.working.begin() + i);
}

// A primal active-set method for a strictly convex QP (Nocedal & Wright, Algorithm 16.3), on the
// rows of `rows`, from the feasible point `start`, for at most `max_iterations` iterations. Each
// iteration solves the equality-constrained QP of the working set W by the range space of
// H = L L' (`llt`), with Y = L^-1 A_W' kept column by column as W changes:
//   (Y' Y) lambda = Y' w - b_W,   z* = L^-T (w - Y lambda),   w = L^-1 (-g),
// then steps towards z* until a row outside W blocks (it joins W; it is independent of W because
// the step lies in the null space of A_W), or drops the row of the most negative multiplier when z*
// is reached. Returns false if `start` is infeasible or the iteration cap is hit; otherwise the
// result, in ws.z, is only a candidate, certified (or not) as Polish certifies.
bool ActiveSetSolve(const QpProblem& q, const ConstraintRows& rows,
                    const Eigen::LLT<Eigen::MatrixXd>& llt, const Eigen::VectorXd& start,
                    double feasibility_tolerance, int max_iterations, ActiveSetWorkspace& ws) {
  const Eigen::Index n = ws.n;
  const Eigen::Index m = rows.b.size();
  ws.z = start;
  ws.change.noalias() = rows.a * ws.z;
  ws.slack = rows.b - ws.change;
  if (m > 0 && ws.slack.minCoeff() < -feasibility_tolerance) return false;
  std::fill(ws.in_working.begin(), ws.in_working.end(), 0);
  ws.working.clear();
  IndependentActiveRows(rows, ws.slack, ws.gram_schmidt, ws.initial);
  for (const Eigen::Index k : ws.initial) AddToWorkingSet(rows, llt, k, ws);

  ws.w = -q.gradient;
  llt.matrixL().solveInPlace(ws.w);
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    const auto r = static_cast<Eigen::Index>(ws.working.size());
    const auto y = ws.y.leftCols(r);
    auto lambda = ws.lambda.head(r);
    ws.target = ws.w;
    if (r > 0) {
      Eigen::Ref<Eigen::MatrixXd> schur = ws.schur.topLeftCorner(r, r);
      // Small sizes: a lazy (coefficient-wise) product instead of the blocked GEMM kernels, and
      // only the lower triangle, the one LLT reads.
      schur.triangularView<Eigen::Lower>() = y.transpose().lazyProduct(y);
      const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> schur_llt(schur);
      if (schur_llt.info() != Eigen::Success) return false;
      lambda.noalias() = y.transpose() * ws.w;
      lambda -= ws.bound.head(r);
      schur_llt.solveInPlace(lambda);
      ws.target.noalias() -= y * lambda;
    }
    llt.matrixU().solveInPlace(ws.target);
    if (!ws.target.allFinite() || !lambda.allFinite()) return false;
    ws.step = ws.target - ws.z;
    const double step_norm = ws.step.lpNorm<Eigen::Infinity>();
    const double scale = 1.0 + ws.z.lpNorm<Eigen::Infinity>() + ws.target.lpNorm<Eigen::Infinity>();
    double alpha = 1.0;
    Eigen::Index blocking = -1;
    // With n rows in W (independent), z* is their vertex: no step is left.
    if (r < n && step_norm > 1e-14 * scale) {
      ws.change.noalias() = rows.a * ws.step;
      for (Eigen::Index k = 0; k < m; ++k) {
        // Rows the step (nearly) runs along cannot block it: that is round-off of a row dependent
        // on W, and adding it would make W singular.
        if (ws.in_working[static_cast<std::size_t>(k)] ||
            ws.change(k) <= 1e-12 * step_norm * ws.row_l1_norm(k)) {
          continue;
        }
        const double room = std::max(0.0, rows.b(k) - rows.a.row(k).dot(ws.z));
        if (room < alpha * ws.change(k)) {
          alpha = room / ws.change(k);
          blocking = k;
        }
      }
    }
    if (blocking >= 0) {
      ws.z += alpha * ws.step;
      AddToWorkingSet(rows, llt, blocking, ws);
      continue;
    }
    ws.z = ws.target;
    Eigen::Index drop = 0;
    if (r > 0 && lambda.minCoeff(&drop) < 0.0) {
      DropFromWorkingSet(drop, ws);
      continue;
    }
    return IsCertifiedMinimiser(q, rows, ws.working, lambda, ws.z, feasibility_tolerance);
  }
  return false;
}

// With a safely positive definite H: the active-set solve from the warm start `solution.z` (whose
// own polish is its first iteration), else from 0 clipped into the box. On success `solution` is
// the certified minimiser (SLSQP not needed).
bool TryActiveSet(const QpProblem& q, const ConstraintRows& rows, const QpSolverOptions& options,
                  QpSolution& solution) {
  const Eigen::LLT<Eigen::MatrixXd> llt(q.hessian);
  if (!IsSafelyPositiveDefinite(q.hessian, llt)) return false;
  const Eigen::Index n = q.num_variables();
  const int max_iterations =
      std::min(options.max_iterations, static_cast<int>(4 * (n + rows.b.size())) + 10);
  ActiveSetWorkspace ws(rows);
  const auto solve_from = [&](const Eigen::VectorXd& start) {
    return ActiveSetSolve(q, rows, llt, start, options.feasibility_tolerance, max_iterations, ws);
  };
  if (!solve_from(solution.z) && !solve_from(StartPoint(q, Eigen::VectorXd()))) return false;
  solution.z = ws.z;
  solution.polished = true;
  solution.nlopt_status = NLOPT_SUCCESS;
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
  if (options.polish && options.active_set && TryActiveSet(problem, rows, options, solution)) {
    Finish(problem, options, solution);
    return solution;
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
    case NLOPT_FAILURE:
      return "NLOPT_FAILURE";
    case NLOPT_INVALID_ARGS:
      return "NLOPT_INVALID_ARGS";
    case NLOPT_OUT_OF_MEMORY:
      return "NLOPT_OUT_OF_MEMORY";
    case NLOPT_ROUNDOFF_LIMITED:
      return "NLOPT_ROUNDOFF_LIMITED";
    case NLOPT_FORCED_STOP:
      return "NLOPT_FORCED_STOP";
    case NLOPT_SUCCESS:
      return "NLOPT_SUCCESS";
    case NLOPT_STOPVAL_REACHED:
      return "NLOPT_STOPVAL_REACHED";
    case NLOPT_FTOL_REACHED:
      return "NLOPT_FTOL_REACHED";
    case NLOPT_XTOL_REACHED:
      return "NLOPT_XTOL_REACHED";
    case NLOPT_MAXEVAL_REACHED:
      return "NLOPT_MAXEVAL_REACHED";
    case NLOPT_MAXTIME_REACHED:
      return "NLOPT_MAXTIME_REACHED";
    default:
      return "unknown";
  }
}

}  // namespace curesim::control
