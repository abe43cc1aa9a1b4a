#pragma once
// The three methods behind SolveQp (qp_solver.hpp), one translation unit each, and what they
// share. Internal: not a public header.
//   qp_polish.cpp      the constraint rows of the problem in z, the working set of a point, the KKT
//                      certification and the polish (the equality-constrained KKT solve);
//   qp_active_set.cpp  the dense primal active-set method, certified as the polish certifies;
//   qp_slsqp.cpp       NLopt's SLSQP on the scaled problem (the only file that includes nlopt.h).
// qp_solver.cpp checks the problem, runs them in order and classifies the outcome.

#include <Eigen/Dense>
#include <vector>

#include "curesim/control/qp_problem.hpp"
#include "curesim/control/qp_solver.hpp"

namespace curesim::control::internal {

// The warm start with non-finite entries replaced by 0 (all of it if its size is wrong), clipped
// into the box.
Eigen::VectorXd StartPoint(const QpProblem& q, const Eigen::VectorXd& warm_start);

// H = L L' with its smallest pivot not too small against its largest diagonal entry (n >= 1):
// the condition for the active set and for kCholesky scaling.
bool IsSafelyPositiveDefinite(const Eigen::MatrixXd& hessian,
                              const Eigen::LLT<Eigen::MatrixXd>& llt);

// Constraint rows a_k' z <= b_k of the problem in z: finite upper bounds, finite lower bounds, rows
// of C with finite d.
struct ConstraintRows {
  Eigen::MatrixXd a;
  Eigen::VectorXd b;
  // The leading rows are the box's: row k < bound_variable.size() is +-e_j, j = bound_variable[k].
  std::vector<Eigen::Index> bound_variable;
};

ConstraintRows AllRows(const QpProblem& q);

// A x into `out` (one entry per row), the numbers of `out.noalias() = rows.a * x` bit for bit: a
// bound row's one term added to +0 (the product's other terms are zeros, which leave each partial
// sum as it is), the other rows by the product of their block (the product sums each row over the
// columns in order, whichever rows it is given).
void RowsTimes(const ConstraintRows& rows, const Eigen::Ref<const Eigen::VectorXd>& x,
               Eigen::Ref<Eigen::VectorXd> out);

// Scratch storage of IndependentActiveRows for n variables.
struct GramSchmidtWorkspace {
  explicit GramSchmidtWorkspace(Eigen::Index n) : basis(n, n), v(n), coefficients(n) {
    bound_kept.reserve(static_cast<std::size_t>(n));
  }
  Eigen::MatrixXd basis;  // orthonormal basis of the rows kept so far, in its leading columns
  Eigen::VectorXd v;
  Eigen::VectorXd coefficients;
  std::vector<bool> bound_kept;  // per variable: a bound on it is kept
};

// The active rows at `slack` (= b - A z), a linearly independent subset of at most n of them, in
// order, into `kept`: Gram-Schmidt (twice, for stability) against the rows kept so far.
void IndependentActiveRows(const ConstraintRows& rows,
                           const Eigen::Ref<const Eigen::VectorXd>& slack, GramSchmidtWorkspace& ws,
                           std::vector<Eigen::Index>& kept);

// The KKT conditions of the QP at `z`, with multipliers `lambda` on the rows `working` and zero on
// the others: lambda >= 0, stationarity H z + g + A_W' lambda = 0 and A_W z = b_W to round-off, and
// feasibility. They are sufficient for a convex QP: `z` is then an exact minimiser.
bool IsCertifiedMinimiser(const QpProblem& q, const ConstraintRows& rows,
                          const std::vector<Eigen::Index>& working,
                          const Eigen::Ref<const Eigen::VectorXd>& lambda, const Eigen::VectorXd& z,
                          double feasibility_tolerance);

// Polishing (as OSQP does): take the active constraints at `z` as the working set W (an
// independent subset) and solve the equality-constrained KKT system
//   [H A_W'; A_W 0] [z*; lambda] = [-g; b_W].
// z* is accepted, into `polished`, only if IsCertifiedMinimiser certifies it. Returns false
// otherwise.
bool Polish(const QpProblem& q, const ConstraintRows& rows, const Eigen::VectorXd& z,
            double feasibility_tolerance, Eigen::VectorXd& polished);

// With a safely positive definite H: the active-set solve from `start` (whose own polish is its
// first iteration), else from 0 clipped into the box. True, with the certified minimiser in
// `minimiser` (which may be `start`), if either start certifies within the iteration cap.
bool SolveByActiveSet(const QpProblem& q, const ConstraintRows& rows,
                      const QpSolverOptions& options, const Eigen::VectorXd& start,
                      Eigen::VectorXd& minimiser);

// What SLSQP gave back.
struct SlsqpOutcome {
  Eigen::VectorXd z;  // the best point NLopt has seen (the start point if it returned none)
  int evaluations = 0;
  // NLopt's stop in our terms: kSolved for its success codes (z still to be checked for
  // feasibility), kMaxIterations for its evaluation (or time) limit, kFailed otherwise.
  QpStatus status = QpStatus::kFailed;
  int nlopt_result = 0;  // the nlopt_result itself, as a diagnostic
};

// NLopt's SLSQP on the problem scaled as `options.scaling` says, from `start` (inside the box).
SlsqpOutcome SolveBySlsqp(const QpProblem& q, const QpSolverOptions& options,
                          const Eigen::VectorXd& start);

}  // namespace curesim::control::internal
