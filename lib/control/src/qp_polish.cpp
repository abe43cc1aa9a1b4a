// The KKT certification shared by the QP's methods, and the polish: the equality-constrained KKT
// solve on the working set of a point (qp_methods.hpp, docs/mpc.md section 6).
#include <cmath>
#include <vector>

#include "qp_methods.hpp"

namespace curesim::control::internal {
namespace {

// Constraints within kActiveSlack (1 + |b_k|) of equality are taken as active.
constexpr double kActiveSlack = 1e-7;

// A row +-e_j: its variable into j. (A row of the column-major A has an inner stride: taken as
// such, not copied into a contiguous temporary.)
bool IsBoundRow(const Eigen::Ref<const Eigen::RowVectorXd, 0, Eigen::InnerStride<>>& a,
                Eigen::Index& j) {
  j = -1;
  for (Eigen::Index c = 0; c < a.size(); ++c) {
    if (a(c) == 0.0) continue;
    if (j >= 0 || (a(c) != 1.0 && a(c) != -1.0)) return false;
    j = c;
  }
  return j >= 0;
}

}  // namespace

ConstraintRows AllRows(const QpProblem& q) {
  const Eigen::Index n = q.num_variables();
  Eigen::Index bounds = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    bounds += (std::isfinite(q.upper(j)) ? 1 : 0) + (std::isfinite(q.lower(j)) ? 1 : 0);
  }
  Eigen::Index m = bounds;
  for (Eigen::Index k = 0; k < q.num_inequalities(); ++k) {
    m += std::isfinite(q.inequality_bound(k)) ? 1 : 0;
  }
  ConstraintRows rows;
  rows.a.resize(m, n);
  rows.a.topRows(bounds).setZero();  // the rows of C below are copied whole
  rows.b.resize(m);
  rows.bound_variable.reserve(static_cast<std::size_t>(2 * n));
  Eigen::Index r = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (std::isfinite(q.upper(j))) {
      rows.a(r, j) = 1.0;
      rows.b(r++) = q.upper(j);
      rows.bound_variable.push_back(j);
    }
    if (std::isfinite(q.lower(j))) {
      rows.a(r, j) = -1.0;
      rows.b(r++) = -q.lower(j);
      rows.bound_variable.push_back(j);
    }
  }
  for (Eigen::Index k = 0; k < q.num_inequalities(); ++k) {
    if (!std::isfinite(q.inequality_bound(k))) continue;
    rows.a.row(r) = q.inequality_matrix.row(k);
    rows.b(r++) = q.inequality_bound(k);
  }
  return rows;
}

void RowsTimes(const ConstraintRows& rows, const Eigen::Ref<const Eigen::VectorXd>& x,
               Eigen::Ref<Eigen::VectorXd> out) {
  const auto bounds = static_cast<Eigen::Index>(rows.bound_variable.size());
  for (Eigen::Index k = 0; k < bounds; ++k) {
    const Eigen::Index j = rows.bound_variable[static_cast<std::size_t>(k)];
    out(k) = 0.0 + rows.a(k, j) * x(j);
  }
  const Eigen::Index others = rows.a.rows() - bounds;
  if (others > 0) out.tail(others).noalias() = rows.a.bottomRows(others) * x;
}

void IndependentActiveRows(const ConstraintRows& rows,
                           const Eigen::Ref<const Eigen::VectorXd>& slack, GramSchmidtWorkspace& ws,
                           std::vector<Eigen::Index>& kept) {
  const Eigen::Index n = rows.a.cols();
  kept.clear();
  // While the rows kept are bounds (+-e_j, AllRows puts them first), a bound's projection is exact:
  // it is new unless its variable is already kept, and then it is itself (the same numbers as the
  // general passes below give on such rows).
  bool only_bounds = true;
  ws.bound_kept.assign(static_cast<std::size_t>(n), false);
  for (Eigen::Index k = 0; k < slack.size() && static_cast<Eigen::Index>(kept.size()) < n; ++k) {
    if (slack(k) > kActiveSlack * (1.0 + std::abs(rows.b(k)))) continue;
    const auto r = static_cast<Eigen::Index>(kept.size());
    if (only_bounds) {
      Eigen::Index j = -1;
      const bool bound = IsBoundRow(rows.a.row(k), j);
      if (bound) {
        if (ws.bound_kept[static_cast<std::size_t>(j)]) continue;  // dependent on the rows kept
        ws.bound_kept[static_cast<std::size_t>(j)] = true;
        ws.basis.col(r) = rows.a.row(k).transpose();
        kept.push_back(k);
        continue;
      }
      only_bounds = false;
    }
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

}  // namespace curesim::control::internal
