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
// One method per file in lib/control/src: qp_active_set.cpp, qp_polish.cpp (with the KKT
// certification both use), qp_slsqp.cpp; qp_solver.cpp checks, orders and classifies.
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
// A polished point is marked `polished`; it counts as converged whatever made SLSQP stop.
//
// Outcomes are data (style.md, failure channels): a solve never throws for an infeasible,
// non-finite or unconverged problem. Its QpStatus is kInvalidProblem when the data are unusable
// (no method runs); else kSolved when z is feasible and certified (active set, polish) or reported
// converged by SLSQP (NLopt's success codes); else, in this order, kMaxIterations (SLSQP's cap),
// kInfeasible (z violates a bound or row by more than the feasibility tolerance), kFailed. Only a
// QpProblem whose dimensions disagree (a programming error) throws std::invalid_argument.
// Deterministic: SLSQP uses no random numbers and the solver sets no time limit.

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
  // (above) runs first; when it certifies its result SLSQP is not run (iterations = 0, kSolved,
  // kActiveSet), otherwise SLSQP runs exactly as without it. Off: SLSQP as before (the solutions
  // agree to round-off; only the reported iterations and method differ).
  bool active_set = true;
};

// How a solve ended: the solver's own codes (OSQP's idea); NLopt's codes are a detail of the
// SLSQP method. `z` is always of size n, and inside the box when the box is non-empty.
enum class QpStatus {
  kSolved,          // z is feasible and a minimiser: certified, or SLSQP converged
  kMaxIterations,   // SLSQP hit `max_iterations`; z is the best feasible point it saw
  kInfeasible,      // no feasible point found; z is where SLSQP stopped
  kInvalidProblem,  // non-finite data, lb > ub or d = -inf: no method ran; z is the start point
  kFailed,          // SLSQP stopped otherwise (round-off limited, out of memory, ...)
};

// Which method produced `z`.
enum class QpMethod {
  kNone,       // none ran: an invalid problem, or n = 0
  kActiveSet,  // the active set certified its result; SLSQP did not run
  kPolished,   // the warm start's polish certified it; SLSQP did not run
  kSlsqp,      // SLSQP ran (`polished` says whether its point was then polished)
};

struct QpSolution {
  Eigen::VectorXd z;  // the solution; if not converged, the best feasible point seen, else the last
  double cost = std::numeric_limits<double>::quiet_NaN();  // 0.5 z'Hz + g'z + c at z
  QpStatus status = QpStatus::kFailed;
  QpMethod method = QpMethod::kNone;
  // SLSQP's objective evaluations (one per iteration plus line-search trials); 0 if SLSQP did not
  // run (the active set's iterations are not counted).
  int iterations = 0;
  bool polished = false;  // z is the exact KKT point of its active set (see above)
  double max_violation = std::numeric_limits<double>::infinity();  // of `z`, see QpProblem
  bool feasible = false;   // max_violation <= feasibility_tolerance
  bool converged = false;  // status == QpStatus::kSolved
  // NLopt's nlopt_result of the SLSQP run, 0 if SLSQP did not run: a diagnostic for logs, not an
  // outcome (that is `status`).
  int slsqp_result = 0;
};

// `warm_start` of the wrong size, or with non-finite entries, is replaced (entry-wise) by 0 clipped
// into the box.
QpSolution SolveQp(const QpProblem& problem, const Eigen::VectorXd& warm_start,
                   const QpSolverOptions& options = {});

// Readable names ("solved", "max iterations", ...; "active set", ...), for logs and reports.
const char* ToString(QpStatus status);
const char* ToString(QpMethod method);

}  // namespace curesim::control
