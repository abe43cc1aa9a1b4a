#pragma once
// Solves the QpProblem of qp_problem.hpp (the MPC's QP, paper Eqs. 28-31; derivations in
// docs/mpc.md section 6),
//
//   minimise 0.5 z' H z + g' z + c   subject to   lb <= z <= ub,   C z <= d,
//
// by default with a small dense primal active-set method (exact, for a safely positive definite H),
// and with NLopt's SLSQP (NLOPT_LD_SLSQP) as its fallback: analytic gradient H z + g, the rows
// C z - d <= 0 as one vector inequality constraint with Jacobian C, the box as NLopt bounds (as
// rows under kCholesky), warm started from z0 clipped into the box.
//
// Active set (`active_set`, on by default; Nocedal & Wright, Algorithm 16.3). From a feasible
// start, each iteration solves the equality-constrained QP of the working set W by the range space
// of H = L L',
//   (Y' Y) lambda = Y' w - b_W,   z* = L^-T (w - Y lambda),   Y = L^-1 A_W',   w = L^-1 (-g),
// and steps towards z* until a row outside W blocks it (the row joins W), or, at z*, drops the row
// of the most negative multiplier; it stops at z* with lambda >= 0. Its result is certified as the
// polish (below) certifies, so it is returned only as an exact KKT point. Tried from the warm start
// (its first iteration is the warm start's polish), then from 0 clipped into the box; if neither
// certifies within `max_iterations` iterations, SLSQP runs exactly as with `active_set = false`.
// The workspace is sized once per call; the iterations allocate nothing.
//
// Preconditioning. SLSQP approximates the Hessian by BFGS updates starting from the identity, so on
// a badly scaled QP it needs many iterations. The solver therefore runs on y with z = T y:
//   kNone      T = I;
//   kDiagonal  T = diag(1 / sqrt(H_ii)) (H_ii > 0, else 1): unit diagonal of T' H T;
//   kCholesky  T = L^-T with H = L L': T' H T = I, so SLSQP's first model is the exact QP and it
//              converges in a few iterations. The box then becomes general rows of the constraint
//              (lb <= T y <= ub). Falls back to kDiagonal when H is not safely positive definite.
//              The default: fewest evaluations and the fastest on the MPC's QPs (bench/).
// The NLopt tolerances (ftol on 0.5 z'Hz + g'z, without c; xtol on y) apply to the scaled problem.
//
// Polishing (optional, on by default; the idea of OSQP's solution polishing). The constraints
// within 1e-7 (1 + |b_k|) of equality at a point are taken as its active set W (a linearly
// independent subset of it), and the equality-constrained KKT system
//   [H A_W'; A_W 0] [z*; lambda_W] = [-g; b_W]
// is solved. If its residuals are at round-off, z* is feasible and lambda_W >= 0, it satisfies the
// KKT conditions, which for a convex QP make it an exact minimiser, and it is returned. Tried
//   * at the warm start first: if its active set is already the optimal one (a converged previous
//     solution, an interior unconstrained optimum), SLSQP is not run (iterations = 0);
//   * after SLSQP, to remove its residual error (about 1e-8) and settle the active constraints
//     exactly on their bounds.
// A polished point is marked `polished`; it counts as converged whatever SLSQP's status was.
//
// Outcomes are data (style.md, failure channels): a solve never throws for an infeasible,
// non-finite or unconverged problem. Only a QpProblem whose dimensions disagree (a programming
// error) throws std::invalid_argument. Deterministic: SLSQP uses no random numbers and the solver
// sets no time limit.

#include <Eigen/Dense>
#include <limits>

#include "curesim/control/qp_problem.hpp"

namespace curesim::control {

enum class QpScaling { kNone, kDiagonal, kCholesky };

struct QpSolverOptions {
  double cost_relative_tolerance = 1e-12;  // NLopt ftol_rel (<= 0 disables)
  double cost_absolute_tolerance = 0.0;    // NLopt ftol_abs (<= 0 disables)
  double step_relative_tolerance = 1e-10;  // NLopt xtol_rel (<= 0 disables)
  double step_absolute_tolerance = 0.0;    // NLopt xtol_abs, every component (<= 0 disables)
  // A point is feasible when no bound or row is violated by more than this (absolute, in the units
  // of z and d). Also passed to NLopt as the tolerance of every row.
  double feasibility_tolerance = 1e-9;
  // Cap on SLSQP's objective evaluations (NLopt maxeval), and on the active set's iterations
  // (which also stop at 4 (n + m) + 10 with m the number of finite bounds and rows).
  int max_iterations = 200;
  QpScaling scaling = QpScaling::kCholesky;
  bool polish = true;
  // With `polish` and a safely positive definite H (the kCholesky test): the active-set solve
  // (above) runs first; when it certifies its result SLSQP is not run (iterations = 0,
  // NLOPT_SUCCESS, polished), otherwise SLSQP runs exactly as without it. Off: SLSQP as before
  // (the solutions agree to round-off; only the reported iterations and status differ).
  bool active_set = true;
};

struct QpSolution {
  Eigen::VectorXd z;  // the solution; if not converged, the best feasible point seen, else the last
  double cost = std::numeric_limits<double>::quiet_NaN();  // 0.5 z'Hz + g'z + c at z
  // nlopt_result: 1..4 success, 5 max evaluations, < 0 failure; -2 (NLOPT_INVALID_ARGS) also for
  // non-finite data or lb > ub, detected before NLopt is called.
  // NLOPT_SUCCESS (1) also when the active set or the polished warm start made SLSQP unnecessary.
  int nlopt_status = 0;
  // SLSQP's objective evaluations (one per iteration plus line-search trials); 0 if SLSQP did not
  // run (the active set's iterations are not counted).
  int iterations = 0;
  bool polished = false;  // z is the exact KKT point of its active set (see above)
  double max_violation = std::numeric_limits<double>::infinity();  // of `z`, see QpProblem
  bool feasible = false;  // max_violation <= feasibility_tolerance
  // `z` is feasible and either polished or reported by NLopt as a success (1..4).
  bool converged = false;
};

// `warm_start` of the wrong size, or with non-finite entries, is replaced (entry-wise) by 0 clipped
// into the box.
QpSolution SolveQp(const QpProblem& problem, const Eigen::VectorXd& warm_start,
                   const QpSolverOptions& options = {});

// Readable name of an nlopt_result code ("NLOPT_FTOL_REACHED", ...), for logs and reports.
const char* NloptStatusName(int nlopt_status);

}  // namespace curesim::control
