// SolveQp: checks the problem, then tries the active set, the polish of the warm start and SLSQP
// (qp_methods.hpp) in that order, and classifies the outcome.
#include "curesim/control/qp_solver.hpp"

#include <nlopt.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "qp_methods.hpp"

namespace curesim::control {
namespace internal {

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

bool IsSafelyPositiveDefinite(const Eigen::MatrixXd& hessian,
                              const Eigen::LLT<Eigen::MatrixXd>& llt) {
  // kCholesky is used only if the smallest pivot of H is not too small against its largest
  // diagonal entry; otherwise T = L^-T would amplify round-off and the diagonal scaling is safer.
  constexpr double kMinPivotRatio = 1e-10;
  const double max_diagonal = hessian.diagonal().maxCoeff();
  if (llt.info() != Eigen::Success || !(max_diagonal > 0.0)) return false;
  const double pivot = llt.matrixLLT().diagonal().minCoeff();
  return pivot * pivot > kMinPivotRatio * max_diagonal;
}

}  // namespace internal

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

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

}  // namespace

QpSolution SolveQp(const QpProblem& problem, const Eigen::VectorXd& warm_start,
                   const QpSolverOptions& options) {
  if (!problem.HasConsistentShape()) {
    throw std::invalid_argument("SolveQp: the dimensions of the QpProblem disagree");
  }
  QpSolution solution;
  solution.z = internal::StartPoint(problem, warm_start);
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

  const internal::ConstraintRows rows =
      options.polish ? internal::AllRows(problem) : internal::ConstraintRows{};
  if (options.polish && options.active_set &&
      internal::SolveByActiveSet(problem, rows, options, solution.z, solution.z)) {
    solution.polished = true;
    solution.nlopt_status = NLOPT_SUCCESS;
    Finish(problem, options, solution);
    return solution;
  }
  if (options.polish) {
    Eigen::VectorXd polished;
    if (internal::Polish(problem, rows, solution.z, options.feasibility_tolerance, polished)) {
      // The warm start's active set is already optimal: no SLSQP iteration is needed.
      solution.z = polished;
      solution.polished = true;
      solution.nlopt_status = NLOPT_SUCCESS;
      Finish(problem, options, solution);
      return solution;
    }
  }

  const internal::SlsqpOutcome slsqp = internal::SolveBySlsqp(problem, options, solution.z);
  solution.z = slsqp.z;
  solution.iterations = slsqp.evaluations;
  solution.nlopt_status = slsqp.nlopt_result;
  if (options.polish && solution.z.allFinite()) {
    Eigen::VectorXd polished;
    if (internal::Polish(problem, rows, solution.z, options.feasibility_tolerance, polished)) {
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
