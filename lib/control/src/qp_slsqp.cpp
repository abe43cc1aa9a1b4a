// SLSQP, the QP's fallback method: NLopt's NLOPT_LD_SLSQP on the problem scaled by z = T y
// (qp_solver.hpp, docs/mpc.md section 6). The only file of the solver that sees NLopt.
#include <nlopt.h>

#include <cmath>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "qp_methods.hpp"

namespace curesim::control::internal {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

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

struct OptimizerDeleter {
  void operator()(nlopt_opt opt) const { nlopt_destroy(opt); }
};

QpStatus StatusOf(nlopt_result result) {
  switch (result) {
    case NLOPT_SUCCESS:
    case NLOPT_STOPVAL_REACHED:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED:
      return QpStatus::kSolved;
    case NLOPT_MAXEVAL_REACHED:
    case NLOPT_MAXTIME_REACHED:
      return QpStatus::kMaxIterations;
    default:  // NLOPT_FAILURE, NLOPT_INVALID_ARGS, NLOPT_OUT_OF_MEMORY, NLOPT_ROUNDOFF_LIMITED, ...
      return QpStatus::kFailed;
  }
}

}  // namespace

SlsqpOutcome SolveBySlsqp(const QpProblem& q, const QpSolverOptions& options,
                          const Eigen::VectorXd& start) {
  SlsqpOutcome outcome;
  outcome.z = start;
  ScaledProblem scaled = Scale(q, options.scaling);
  std::unique_ptr<nlopt_opt_s, OptimizerDeleter> opt(
      nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(q.num_variables())));
  if (!opt) {
    outcome.nlopt_result = NLOPT_OUT_OF_MEMORY;
    outcome.status = StatusOf(NLOPT_OUT_OF_MEMORY);
    return outcome;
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
  Eigen::VectorXd y = scaled.inverse * start;
  y = y.cwiseMax(scaled.lower).cwiseMin(scaled.upper);
  double minimum = kInfinity;
  const nlopt_result result = nlopt_optimize(opt.get(), y.data(), &minimum);
  outcome.nlopt_result = result;
  outcome.status = StatusOf(result);
  outcome.evaluations = scaled.evaluations;
  if (y.allFinite()) outcome.z = scaled.transform * y;
  return outcome;
}

}  // namespace curesim::control::internal
