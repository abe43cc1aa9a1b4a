// The dense primal active-set method of SolveQp (Nocedal & Wright, Algorithm 16.3), on the range
// space of H = L L' (qp_solver.hpp, docs/mpc.md section 6).
#include <algorithm>
#include <vector>

#include "qp_methods.hpp"

namespace curesim::control::internal {
namespace {

// Storage of ActiveSetSolve for n variables and m rows, sized once per SolveQp and shared by its
// starts, so that the iterations allocate nothing; the vectors are columns of three matrices (three
// allocations, not eleven). W = (W_0, ..., W_(r-1)) is the working set.
struct ActiveSetWorkspace {
  explicit ActiveSetWorkspace(const ConstraintRows& rows)
      : n(rows.a.cols()),
        per_variable(n, 5),
        per_row(rows.b.size(), 3),
        square(n, 2 * n),
        z(n),
        target(per_variable.col(0)),
        step(per_variable.col(1)),
        w(per_variable.col(2)),
        bound(per_variable.col(3)),
        lambda(per_variable.col(4)),
        row_l1_norm(per_row.col(0)),
        slack(per_row.col(1)),
        change(per_row.col(2)),
        y(square.leftCols(n)),
        schur(square.rightCols(n)),
        gram_schmidt(n),
        in_working(static_cast<std::size_t>(rows.b.size()), 0) {
    row_l1_norm = rows.a.rowwise().lpNorm<1>();
    initial.reserve(static_cast<std::size_t>(n));
    working.reserve(static_cast<std::size_t>(n));
  }
  ActiveSetWorkspace(const ActiveSetWorkspace&) = delete;  // the views below would not follow
  ActiveSetWorkspace& operator=(const ActiveSetWorkspace&) = delete;

  Eigen::Index n;
  Eigen::MatrixXd per_variable;  // the storage of the views below
  Eigen::MatrixXd per_row;
  Eigen::MatrixXd square;
  Eigen::VectorXd z;
  Eigen::Ref<Eigen::VectorXd> target, step, w;
  Eigen::Ref<Eigen::VectorXd> bound;  // entry i: b_(W_i)
  Eigen::Ref<Eigen::VectorXd> lambda;
  Eigen::Ref<Eigen::VectorXd> row_l1_norm;    // per row: ||a_k||_1
  Eigen::Ref<Eigen::VectorXd> slack, change;  // per row
  Eigen::Ref<Eigen::MatrixXd> y;              // column i: L^-1 a_(W_i)
  Eigen::Ref<Eigen::MatrixXd> schur;  // leading r x r block: Y' Y = A_W H^-1 A_W' (lower triangle)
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

// The equality-constrained QP of the working set W: its minimiser z* into ws.target and its
// multipliers into the leading entries of ws.lambda. False if the Schur complement is not
// positive definite or the result is not finite.
bool SolveOnWorkingSet(const Eigen::LLT<Eigen::MatrixXd>& llt, ActiveSetWorkspace& ws) {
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
  return ws.target.allFinite() && lambda.allFinite();
}

// The step ws.step from ws.z towards ws.target, and the row outside W that blocks it first
// (with the step length `alpha` that reaches it), or -1 if none does (alpha stays 1).
Eigen::Index BlockingRow(const ConstraintRows& rows, ActiveSetWorkspace& ws, double& alpha) {
  const Eigen::Index m = rows.b.size();
  ws.step = ws.target - ws.z;
  const double step_norm = ws.step.lpNorm<Eigen::Infinity>();
  const double scale = 1.0 + ws.z.lpNorm<Eigen::Infinity>() + ws.target.lpNorm<Eigen::Infinity>();
  Eigen::Index blocking = -1;
  // With n rows in W (independent), z* is their vertex: no step is left.
  if (static_cast<Eigen::Index>(ws.working.size()) < ws.n && step_norm > 1e-14 * scale) {
    RowsTimes(rows, ws.step, ws.change);
    const auto bounds = static_cast<Eigen::Index>(rows.bound_variable.size());
    for (Eigen::Index k = 0; k < m; ++k) {
      // Rows the step (nearly) runs along cannot block it: that is round-off of a row dependent
      // on W, and adding it would make W singular. The round-off is that of z and z* (each meets
      // A_W to its own last bits), not of the step, so it is measured against their scale: a short
      // step at a degenerate vertex (several dependent rows active, e.g. the box and the input
      // rows at x_start) would otherwise let a dependent row in.
      if (ws.in_working[static_cast<std::size_t>(k)] ||
          ws.change(k) <= 1e-12 * scale * ws.row_l1_norm(k)) {
        continue;
      }
      // A bound row's a_k' z is its one term (give or take the sign of a zero, which the max
      // drops).
      const double a_z = k < bounds ? rows.a(k, rows.bound_variable[static_cast<std::size_t>(k)]) *
                                          ws.z(rows.bound_variable[static_cast<std::size_t>(k)])
                                    : rows.a.row(k).dot(ws.z);
      const double room = std::max(0.0, rows.b(k) - a_z);
      if (room < alpha * ws.change(k)) {
        alpha = room / ws.change(k);
        blocking = k;
      }
    }
  }
  return blocking;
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
  const Eigen::Index m = rows.b.size();
  ws.z = start;
  RowsTimes(rows, ws.z, ws.change);
  ws.slack = rows.b - ws.change;
  if (m > 0 && ws.slack.minCoeff() < -feasibility_tolerance) return false;
  std::fill(ws.in_working.begin(), ws.in_working.end(), 0);
  ws.working.clear();
  IndependentActiveRows(rows, ws.slack, ws.gram_schmidt, ws.initial);
  for (const Eigen::Index k : ws.initial) AddToWorkingSet(rows, llt, k, ws);

  ws.w = -q.gradient;
  llt.matrixL().solveInPlace(ws.w);
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    if (!SolveOnWorkingSet(llt, ws)) return false;
    double alpha = 1.0;
    const Eigen::Index blocking = BlockingRow(rows, ws, alpha);
    if (blocking >= 0) {
      ws.z += alpha * ws.step;
      AddToWorkingSet(rows, llt, blocking, ws);
      continue;
    }
    ws.z = ws.target;
    const auto lambda = ws.lambda.head(static_cast<Eigen::Index>(ws.working.size()));
    Eigen::Index drop = 0;
    if (lambda.size() > 0 && lambda.minCoeff(&drop) < 0.0) {
      DropFromWorkingSet(drop, ws);
      continue;
    }
    return IsCertifiedMinimiser(q, rows, ws.working, lambda, ws.z, feasibility_tolerance);
  }
  return false;
}

}  // namespace

bool SolveByActiveSet(const QpProblem& q, const ConstraintRows& rows,
                      const QpSolverOptions& options, const Eigen::VectorXd& start,
                      Eigen::VectorXd& minimiser) {
  const Eigen::LLT<Eigen::MatrixXd> llt(q.hessian);
  if (!IsSafelyPositiveDefinite(q.hessian, llt)) return false;
  const Eigen::Index n = q.num_variables();
  const int max_iterations =
      std::min(options.max_iterations, static_cast<int>(4 * (n + rows.b.size())) + 10);
  ActiveSetWorkspace ws(rows);
  const auto solve_from = [&](const Eigen::VectorXd& from) {
    return ActiveSetSolve(q, rows, llt, from, options.feasibility_tolerance, max_iterations, ws);
  };
  if (!solve_from(start) && !solve_from(StartPoint(q, Eigen::VectorXd()))) return false;
  minimiser = ws.z;
  return true;
}

}  // namespace curesim::control::internal
