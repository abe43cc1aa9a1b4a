// SolveQp: checks the problem, then tries the active set, the polish of the warm start and SLSQP
// (qp_methods.hpp) in that order, and classifies the outcome.
#include "curesim/control/qp_solver.hpp"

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

// Clips round-off (the box may be carried by rows of the scaled problem), evaluates z and
// classifies the outcome. `reading` is what the method that produced z said of its stop: kSolved
// for a certified point and for SLSQP's success codes, SLSQP's other stops as SlsqpOutcome says.
void Finish(const QpProblem& q, const QpSolverOptions& options, QpStatus reading, QpSolution& s) {
  for (Eigen::Index j = 0; j < s.z.size(); ++j) {
    if (s.z(j) < q.lower(j)) s.z(j) = q.lower(j);
    if (s.z(j) > q.upper(j)) s.z(j) = q.upper(j);
  }
  s.cost = q.Cost(s.z);
  s.max_violation = q.MaxViolation(s.z);
  s.feasible = s.max_violation <= options.feasibility_tolerance;
  s.converged = s.feasible && std::isfinite(s.cost) && (s.polished || reading == QpStatus::kSolved);
  if (s.converged) {
    s.status = QpStatus::kSolved;
  } else if (reading == QpStatus::kMaxIterations || reading == QpStatus::kInvalidProblem) {
    s.status = reading;
  } else if (!s.feasible) {
    s.status = QpStatus::kInfeasible;
  } else {
    s.status = QpStatus::kFailed;
  }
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
    Finish(problem, options, QpStatus::kInvalidProblem, solution);
    return solution;
  }
  if (n == 0) {
    Finish(problem, options, QpStatus::kSolved, solution);
    return solution;
  }

  const internal::ConstraintRows rows =
      options.polish ? internal::AllRows(problem) : internal::ConstraintRows{};
  if (options.polish && options.active_set &&
      internal::SolveByActiveSet(problem, rows, options, solution.z, solution.z)) {
    solution.polished = true;
    solution.method = QpMethod::kActiveSet;
    Finish(problem, options, QpStatus::kSolved, solution);
    return solution;
  }
  if (options.polish) {
    Eigen::VectorXd polished;
    if (internal::Polish(problem, rows, solution.z, options.feasibility_tolerance, polished)) {
      // The warm start's active set is already optimal: no SLSQP iteration is needed.
      solution.z = polished;
      solution.polished = true;
      solution.method = QpMethod::kPolished;
      Finish(problem, options, QpStatus::kSolved, solution);
      return solution;
    }
  }

  const internal::SlsqpOutcome slsqp = internal::SolveBySlsqp(problem, options, solution.z);
  solution.method = QpMethod::kSlsqp;
  solution.z = slsqp.z;
  solution.iterations = slsqp.evaluations;
  solution.slsqp_result = slsqp.nlopt_result;
  if (options.polish && solution.z.allFinite()) {
    Eigen::VectorXd polished;
    if (internal::Polish(problem, rows, solution.z, options.feasibility_tolerance, polished)) {
      solution.z = polished;
      solution.polished = true;
    }
  }
  Finish(problem, options, slsqp.status, solution);
  return solution;
}

const char* ToString(QpStatus status) {
  switch (status) {
    case QpStatus::kSolved:
      return "solved";
    case QpStatus::kMaxIterations:
      return "max iterations";
    case QpStatus::kInfeasible:
      return "infeasible";
    case QpStatus::kInvalidProblem:
      return "invalid problem";
    case QpStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

const char* ToString(QpMethod method) {
  switch (method) {
    case QpMethod::kNone:
      return "none";
    case QpMethod::kActiveSet:
      return "active set";
    case QpMethod::kPolished:
      return "polished";
    case QpMethod::kSlsqp:
      return "SLSQP";
  }
  return "unknown";
}

}  // namespace curesim::control
