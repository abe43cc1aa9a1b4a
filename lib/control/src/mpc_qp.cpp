#include "curesim/control/mpc_qp.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "curesim/common/cpu_features.hpp"

namespace curesim::control {
namespace {

void CheckSize(const char* what, const Eigen::MatrixXd& m, Eigen::Index rows, Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols) {
    throw std::invalid_argument(std::string("BuildMpcQp: ") + what + " is " +
                                std::to_string(m.rows()) + " x " + std::to_string(m.cols()) +
                                ", expected " + std::to_string(rows) + " x " +
                                std::to_string(cols));
  }
}

// K_ll' of AddCost on the footprint, k = sum_{i=l}^{H_p-1} w_i o S_(i-l'+1), i ascending, from the
// weighted sums w_i = 2 q_i S_(i-l+1): plain loops that vectorise across the cells (in AVX
// registers in the AVX2 variant; no FMA, so the same numbers either way).
inline __attribute__((always_inline)) void CouplingLoops(int l, int lp,
                                                         const Eigen::ArrayXXd& weighted,
                                                         const Eigen::MatrixXd& sums,
                                                         Eigen::ArrayXd& k) {
  const Eigen::Index f = k.size();
  double* __restrict out = k.data();
  {
    const double* __restrict w = &weighted(0, l);
    const double* __restrict s = &sums(0, l - lp);
    for (Eigen::Index r = 0; r < f; ++r) out[r] = w[r] * s[r];
  }
  for (Eigen::Index i = l + 1; i < weighted.cols(); ++i) {
    const double* __restrict w = &weighted(0, i);
    const double* __restrict s = &sums(0, i - lp);
    for (Eigen::Index r = 0; r < f; ++r) out[r] += w[r] * s[r];
  }
}

__attribute__((target("avx2"))) void CouplingAvx2(int l, int lp, const Eigen::ArrayXXd& weighted,
                                                  const Eigen::MatrixXd& sums, Eigen::ArrayXd& k) {
  CouplingLoops(l, lp, weighted, sums, k);
}

void CouplingSse2(int l, int lp, const Eigen::ArrayXXd& weighted, const Eigen::MatrixXd& sums,
                  Eigen::ArrayXd& k) {
  CouplingLoops(l, lp, weighted, sums, k);
}

// AddCost's weighted sums w_i = 2 q_i S_(i-l+1) for i = l .. H_p-1 into the columns of `weighted`,
// and the gradient's sum over them of w_i o e_i into `gradient` (zero on entry), i ascending: one
// pass for both, plain loops that vectorise across the cells (AVX registers in the AVX2 variant; no
// FMA, so the same numbers either way, those of two array expressions).
inline __attribute__((always_inline)) void WeightedSumsLoops(int l, const Eigen::ArrayXXd& q,
                                                             const Eigen::MatrixXd& sums,
                                                             const Eigen::ArrayXXd& e,
                                                             Eigen::ArrayXXd& weighted,
                                                             Eigen::ArrayXd& gradient) {
  const Eigen::Index f = gradient.size();
  double* __restrict g = gradient.data();
  for (Eigen::Index i = l; i < q.cols(); ++i) {
    const double* __restrict q_i = &q(0, i);
    const double* __restrict s_il = &sums(0, i - l);
    const double* __restrict e_i = &e(0, i);
    double* __restrict w_i = &weighted(0, i);
    for (Eigen::Index r = 0; r < f; ++r) {
      w_i[r] = q_i[r] * s_il[r];
      g[r] += w_i[r] * e_i[r];
    }
  }
}

__attribute__((target("avx2"))) void WeightedSumsAvx2(int l, const Eigen::ArrayXXd& q,
                                                      const Eigen::MatrixXd& sums,
                                                      const Eigen::ArrayXXd& e,
                                                      Eigen::ArrayXXd& weighted,
                                                      Eigen::ArrayXd& gradient) {
  WeightedSumsLoops(l, q, sums, e, weighted, gradient);
}

void WeightedSumsSse2(int l, const Eigen::ArrayXXd& q, const Eigen::MatrixXd& sums,
                      const Eigen::ArrayXXd& e, Eigen::ArrayXXd& weighted,
                      Eigen::ArrayXd& gradient) {
  WeightedSumsLoops(l, q, sums, e, weighted, gradient);
}

// H, g and c of the header: R on the diagonal, then the footprint's sum_i X_i' Q_i X_i.
void AddCost(common::SimdPath path, const CondensedPrediction& prediction, const MpcQpSpec& spec,
             QpProblem& qp) {
  const int hp = prediction.prediction_horizon;
  const int hu = prediction.control_horizon;
  const Eigen::Index n = prediction.num_variables();
  qp.hessian = Eigen::MatrixXd::Zero(n, n);
  qp.gradient = Eigen::VectorXd::Zero(n);
  for (int l = 0; l < hu; ++l)
    qp.hessian.diagonal().segment(2 * l, 2) = 2.0 * spec.increment_weight;

  // On the footprint F only (X_i and Q_i vanish elsewhere), from the factors of X_i
  // (condensed_prediction.hpp): its block column l is diag(S_(i-l+1)) B_F for l <= i, zero for
  // l > i. So block (l, l') of H (l >= l') is sum_r b_r b_r' K_ll'(r) with
  //   K_ll'(r) = sum_{i=l}^{H_p-1} 2 q_i(r) S_(i-l+1)(r) S_(i-l'+1)(r),
  // three distinct entries per block (b_r b_r' is symmetric), and block l of g is
  // sum_r b_r sum_{i>=l} 2 q_i(r) e_i(r) S_(i-l+1)(r); each a sum over F of vectors over F.
  // H is symmetric: only its lower triangle is summed, then mirrored.
  const auto f = static_cast<Eigen::Index>(prediction.rows.size());
  const Eigen::MatrixXd& sums = prediction.footprint_sums;
  Eigen::ArrayXXd q(f, hp);  // 2 q_i on F
  Eigen::ArrayXXd e(f, hp);  // e_i on F
  // c's terms q_i e_i^2 on every cell, +0 off F, summed over all N cells: in the order of the dot
  // product of q_i and e_i^2 over every cell (Eigen's reduction of an N-vector either way), as c
  // was summed when the spec covered every cell; a +0 leaves each partial sum as it is.
  Eigen::VectorXd terms = Eigen::VectorXd::Zero(prediction.num_cells());
  for (int i = 0; i < hp; ++i) {
    for (Eigen::Index r = 0; r < f; ++r) {
      const Eigen::Index j = prediction.rows[r];
      const double weight = spec.state_weight(r, i);
      const double error = prediction.free_response(j, i) - spec.reference(r, i);
      q(r, i) = 2.0 * weight;
      e(r, i) = error;
      terms(j) = weight * (error * error);
    }
    qp.constant += terms.sum();
  }
  const auto b_u = prediction.footprint_b.col(0).array();
  const auto b_x = prediction.footprint_b.col(1).array();
  const Eigen::ArrayXd b_uu = b_u.square();
  const Eigen::ArrayXd b_ux = b_u * b_x;
  const Eigen::ArrayXd b_xx = b_x.square();
  Eigen::ArrayXXd weighted_sums(f, hp);  // column i: 2 q_i S_(i-l+1), for i >= l
  Eigen::ArrayXd k(f);
  Eigen::ArrayXd gradient(f);
  for (int l = 0; l < hu; ++l) {
    gradient.setZero();
    (path == common::SimdPath::kAvx2 ? WeightedSumsAvx2 : WeightedSumsSse2)(
        l, q, sums, e, weighted_sums, gradient);
    qp.gradient(2 * l) += (b_u * gradient).sum();
    qp.gradient(2 * l + 1) += (b_x * gradient).sum();
    for (int lp = 0; lp <= l; ++lp) {
      CostCoupling(path, l, lp, weighted_sums, sums, k);
      const double h_ux = (b_ux * k).sum();
      qp.hessian(2 * l, 2 * lp) += (b_uu * k).sum();
      qp.hessian(2 * l + 1, 2 * lp) += h_ux;
      qp.hessian(2 * l + 1, 2 * lp + 1) += (b_xx * k).sum();
      if (lp < l) qp.hessian(2 * l, 2 * lp + 1) += h_ux;
    }
  }
  for (Eigen::Index col = 0; col < n; ++col) {
    for (Eigen::Index row = col + 1; row < n; ++row) qp.hessian(col, row) = qp.hessian(row, col);
  }
}

// The box: the increment bounds, and at i = 0 the input bounds too.
void SetBox(const MpcQpSpec& spec, int hu, const SourceInput& previous,
            const SourceInput& input_lower, const SourceInput& input_upper, QpProblem& qp) {
  const Eigen::Index n = 2 * static_cast<Eigen::Index>(hu);
  qp.lower.resize(n);
  qp.upper.resize(n);
  for (int l = 0; l < hu; ++l) {
    qp.lower.segment(2 * l, 2) = spec.increment_lower;
    qp.upper.segment(2 * l, 2) = spec.increment_upper;
  }
  qp.lower.head(2) = qp.lower.head(2).cwiseMax(input_lower - previous);
  qp.upper.head(2) = qp.upper.head(2).cwiseMin(input_upper - previous);
}

// U(k+i) for i >= 1 through the cumulative sum: +-(sum_{l<=i} dU_c(l)) <= bound, without the rows
// that no point of the box can violate (presolve). The rows kept are decided first, so that C and d
// are sized once.
void SetInputRows(int hu, const SourceInput& previous, const SourceInput& input_lower,
                  const SourceInput& input_upper, QpProblem& qp) {
  const Eigen::Index n = 2 * static_cast<Eigen::Index>(hu);
  struct InputRow {
    int step;
    Eigen::Index channel;
    double sign;  // +1: the sum's upper bound; -1: its negation's, i.e. the lower bound
    double room;
  };
  std::vector<InputRow> kept;
  kept.reserve(static_cast<std::size_t>(std::max(0, 4 * (hu - 1))));
  for (int i = 1; i < hu; ++i) {
    for (Eigen::Index c = 0; c < 2; ++c) {
      double box_max = 0.0, box_min = 0.0;  // of sum' z over the box
      for (int l = 0; l <= i; ++l) {
        box_max += qp.upper(2 * l + c);
        box_min += qp.lower(2 * l + c);
      }
      const double upper_room = input_upper(c) - previous(c);
      const double lower_room = previous(c) - input_lower(c);
      if (std::isfinite(upper_room) && !(box_max <= upper_room))
        kept.push_back({i, c, 1.0, upper_room});
      if (std::isfinite(lower_room) && !(-box_min <= lower_room)) {
        kept.push_back({i, c, -1.0, lower_room});
      }
    }
  }
  const auto m = static_cast<Eigen::Index>(kept.size());
  qp.inequality_matrix.resize(m, n);
  qp.inequality_bound.resize(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    const InputRow& row = kept[static_cast<std::size_t>(k)];
    // The row of the sum, or of its negation (whose zeros are -0, as -sum's were).
    qp.inequality_matrix.row(k).setConstant(row.sign * 0.0);
    for (int l = 0; l <= row.step; ++l) qp.inequality_matrix(k, 2 * l + row.channel) = row.sign;
    qp.inequality_bound(k) = row.room;
  }
}

}  // namespace

void CostCoupling(common::SimdPath path, int l, int lp, const Eigen::ArrayXXd& weighted,
                  const Eigen::MatrixXd& sums, Eigen::ArrayXd& k) {
  (path == common::SimdPath::kAvx2 ? CouplingAvx2 : CouplingSse2)(l, lp, weighted, sums, k);
}

QpProblem BuildMpcQp(const CondensedPrediction& prediction, const MpcQpSpec& spec) {
  return BuildMpcQp(common::FastestSimdPath(), prediction, spec);
}

QpProblem BuildMpcQp(common::SimdPath path, const CondensedPrediction& prediction,
                     const MpcQpSpec& spec) {
  const auto f = static_cast<Eigen::Index>(prediction.rows.size());
  const int hp = prediction.prediction_horizon;
  CheckSize("reference", spec.reference, f, hp);
  CheckSize("state_weight", spec.state_weight, f, hp);
  if ((spec.state_weight.array() < 0.0).any() || (spec.increment_weight.array() < 0.0).any()) {
    throw std::invalid_argument("BuildMpcQp: the weights Q and R must be >= 0");
  }
  QpProblem qp;
  AddCost(path, prediction, spec, qp);
  // Input bounds, widened to contain U(k-1) (see the header).
  const SourceInput& previous = prediction.previous_input;
  const SourceInput input_lower = spec.input_lower.cwiseMin(previous);
  const SourceInput input_upper = spec.input_upper.cwiseMax(previous);
  SetBox(spec, prediction.control_horizon, previous, input_lower, input_upper, qp);
  SetInputRows(prediction.control_horizon, previous, input_lower, input_upper, qp);
  return qp;
}

Eigen::MatrixXd IncrementSummation(int control_horizon) {
  const Eigen::Index n = 2 * static_cast<Eigen::Index>(control_horizon);
  Eigen::MatrixXd t = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < control_horizon; ++i) {
    for (Eigen::Index l = 0; l <= i; ++l) t.block(2 * i, 2 * l, 2, 2).setIdentity();
  }
  return t;
}

Eigen::VectorXd InputSequence(const SourceInput& previous_input, const Eigen::VectorXd& z) {
  if (z.size() % 2 != 0) {
    throw std::invalid_argument("InputSequence: z must hold pairs (du_m, dx_a)");
  }
  Eigen::VectorXd inputs(z.size());
  SourceInput u = previous_input;
  for (Eigen::Index l = 0; l < z.size() / 2; ++l) {
    u += z.segment<2>(2 * l);
    inputs.segment<2>(2 * l) = u;
  }
  return inputs;
}

Eigen::VectorXd ShiftIncrements(const Eigen::VectorXd& z) {
  if (z.size() % 2 != 0) {
    throw std::invalid_argument("ShiftIncrements: z must hold pairs (du_m, dx_a)");
  }
  Eigen::VectorXd shifted = Eigen::VectorXd::Zero(z.size());
  if (z.size() > 2) shifted.head(z.size() - 2) = z.tail(z.size() - 2);
  return shifted;
}

}  // namespace curesim::control
