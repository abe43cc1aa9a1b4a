// Lawson-Hanson active set for min 0.5 v'Hv - f'v, v >= 0 (see the header).
#include "curesim/control/plan_nonnegative_qp.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "curesim/control/plan_kernels.hpp"

namespace curesim::control {
namespace {

// Two doubles, one SSE2 register; four, one AVX register.
using Pair = double __attribute__((vector_size(16)));
using Quad = double __attribute__((vector_size(32)));

// FactorColumn on B registers of rows starting at row k of column c: each row's sum over t in
// order, then its division, as the scalar formula.
template <typename Vector, int B>
inline __attribute__((always_inline)) void FactorRows(Eigen::MatrixXd& l, Eigen::Index c,
                                                      Eigen::Index k) {
  constexpr Eigen::Index kLanes = sizeof(Vector) / sizeof(double);
  double* __restrict column = l.col(c).data() + k;
  Vector rows[B];
  for (int b = 0; b < B; ++b) __builtin_memcpy(&rows[b], column + kLanes * b, sizeof rows[b]);
  // Column t from row k, and L_ct at an offset from it: one pointer to advance, and a count down
  // to zero, for the loop's few instructions besides the sums.
  const double* __restrict column_t = l.data() + k;
  const Eigen::Index stride = l.rows();
  const Eigen::Index l_ct_offset = c - k;
  for (Eigen::Index t = c; t > 0; --t, column_t += stride) {
    const double l_ct = column_t[l_ct_offset];  // broadcast to every lane
    for (int b = 0; b < B; ++b) {
      Vector earlier;
      __builtin_memcpy(&earlier, column_t + kLanes * b, sizeof earlier);
      rows[b] -= earlier * l_ct;
    }
  }
  const double diagonal = l(c, c);
  for (int b = 0; b < B; ++b) {
    rows[b] /= diagonal;
    __builtin_memcpy(column + kLanes * b, &rows[b], sizeof rows[b]);
  }
}

// The rows by two registers at a time while more than one register's rows are left, then one; the
// last block may run up to L - 1 rows past k_all (into the rows that FactorColumn may overwrite).
template <typename Vector>
inline __attribute__((always_inline)) void FactorColumnRows(Eigen::MatrixXd& l, Eigen::Index c,
                                                            Eigen::Index k_all) {
  constexpr Eigen::Index kLanes = sizeof(Vector) / sizeof(double);
  static_assert(kLanes - 1 <= kFactorColumnOverrun);
  Eigen::Index k = c + 1;
  for (; k_all - k > kLanes; k += 2 * kLanes) FactorRows<Vector, 2>(l, c, k);
  if (k < k_all) FactorRows<Vector, 1>(l, c, k);
}

__attribute__((target("avx2"))) void FactorColumnAvx2(Eigen::MatrixXd& l, Eigen::Index c,
                                                      Eigen::Index k_all) {
  FactorColumnRows<Quad>(l, c, k_all);
}

void FactorColumnSse2(Eigen::MatrixXd& l, Eigen::Index c, Eigen::Index k_all) {
  FactorColumnRows<Pair>(l, c, k_all);
}

}  // namespace

// Only the choice of the kernel, so that it inlines into its caller here.
void FactorColumn(common::SimdPath path, Eigen::MatrixXd& l, Eigen::Index c, Eigen::Index k_all) {
  (path == common::SimdPath::kAvx2 ? FactorColumnAvx2 : FactorColumnSse2)(l, c, k_all);
}

namespace {

// The Cholesky factor H_PP = L L' of the free set P, its rows in the order the variables joined P
// (a variable joins as a new last row, a bordered factorisation; one that leaves is deleted and the
// factor made triangular again by Givens rotations), so that a change of P costs O(|P|^2) instead
// of a new factorisation.
class FreeSetFactor {
 public:
  // L's rows past n are room for AddAll's row of f_P and FactorColumn's overrun.
  explicit FreeSetFactor(Eigen::Index n) : l_(n + 1 + kFactorColumnOverrun, n), work_(n) {
    order_.reserve(n);
  }

  // Adds variable j to P; false if H_PP would not be safely positive definite (its new pivot not
  // above round-off of H_jj).
  bool Add(const Eigen::MatrixXd& h, Eigen::Index j) {
    forward_solved_ = false;
    const auto k = static_cast<Eigen::Index>(order_.size());
    auto row = work_.head(k);
    for (Eigen::Index i = 0; i < k; ++i) row(i) = h(order_[static_cast<std::size_t>(i)], j);
    ForwardSolve(k, row.data());
    const double pivot = h(j, j) - row.squaredNorm();
    if (!(pivot > 1e-14 * h(j, j))) return false;
    l_.row(k).head(k) = row.transpose();
    l_(k, k) = std::sqrt(pivot);
    order_.push_back(j);
    return true;
  }

  // Adds the variables `joining`, in order, to an empty P: the factor that Add, one after the
  // other, gives, each entry by the same operations (L_kc = (H_ck - sum_(t<c) L_ct L_kt, t
  // ascending) / L_cc, the pivot H_kk - |L_k,<k|^2), but column by column over all the rows at
  // once, so that the rows' divisions and products overlap instead of forming one chain of
  // substitutions per row. False where Add would fail. `joining` ascending. Along with the
  // columns, the row k_all under them, f_P, becomes y of L y = f_P, y_c = (f_c - sum_(t<c) L_ct
  // y_t, t ascending) / L_cc, ForwardSolve's operations: the next Solve only substitutes back.
  bool AddAll(const Eigen::MatrixXd& h, const Eigen::VectorXd& f,
              const std::vector<Eigen::Index>& joining) {
    const auto k_all = static_cast<Eigen::Index>(joining.size());
    // Row k_all: f_P; the rows past it that FactorColumn's last registers read: zero, so numbers.
    for (Eigen::Index c = 0; c < k_all; ++c) {
      l_(k_all, c) = f(joining[static_cast<std::size_t>(c)]);
      for (Eigen::Index k = k_all + 1; k <= k_all + kFactorColumnOverrun; ++k) l_(k, c) = 0.0;
    }
    // Every variable joins (the usual warm start): the rows of H's columns in order.
    const bool all_variables = k_all > 0 && joining.back() == k_all - 1;
    for (Eigen::Index c = 0; c < k_all; ++c) {
      const Eigen::Index j = joining[static_cast<std::size_t>(c)];
      // Row c is complete: its pivot as Add computes it, on a contiguous copy.
      auto row = work_.head(c);
      for (Eigen::Index t = 0; t < c; ++t) row(t) = l_(c, t);
      const double pivot = h(j, j) - row.squaredNorm();
      if (!(pivot > 1e-14 * h(j, j))) return false;
      l_(c, c) = std::sqrt(pivot);
      order_.push_back(j);
      // Column c below the diagonal, for every row still to join: H_ck from column c of H, which
      // is exactly symmetric (H_kc, contiguous).
      double* column = l_.col(c).data();
      const double* h_j = h.col(j).data();
      if (all_variables) {
        for (Eigen::Index k = c + 1; k < k_all; ++k) column[k] = h_j[k];
      } else {
        for (Eigen::Index k = c + 1; k < k_all; ++k)
          column[k] = h_j[joining[static_cast<std::size_t>(k)]];
      }
      FactorColumn(common::FastestSimdPath(), l_, c, k_all + 1);
    }
    forward_solved_ = true;
    return true;
  }

  // Removes variable j from P.
  void Remove(Eigen::Index j) {
    forward_solved_ = false;
    const auto k = static_cast<Eigen::Index>(order_.size());
    const auto p =
        static_cast<Eigen::Index>(std::find(order_.begin(), order_.end(), j) - order_.begin());
    // Without row p, rows p .. k - 2 reach one column past the diagonal: rotate it away. Row i
    // takes row i + 1's first i + 2 entries, copied down each column (contiguous), not by rows.
    for (Eigen::Index c = 0; c < k; ++c) {
      double* column = l_.col(c).data();
      for (Eigen::Index i = std::max(p, c - 1); i + 1 < k; ++i) column[i] = column[i + 1];
    }
    for (Eigen::Index c = p; c + 1 < k; ++c) {
      const double a = l_(c, c);
      const double b = l_(c, c + 1);
      const double r = std::hypot(a, b);
      const double cosine = a / r;
      const double sine = b / r;
      for (Eigen::Index i = c; i + 1 < k; ++i) {
        const double x = l_(i, c);
        const double y = l_(i, c + 1);
        l_(i, c) = cosine * x + sine * y;
        l_(i, c + 1) = cosine * y - sine * x;
      }
    }
    order_.erase(order_.begin() + p);
  }

  // The minimiser of the QP restricted to P (the others held at 0): H_PP s_P = f_P.
  void Solve(const Eigen::VectorXd& f, Eigen::VectorXd& s) {
    const auto k = static_cast<Eigen::Index>(order_.size());
    auto x = work_.head(k);
    if (forward_solved_) {
      for (Eigen::Index i = 0; i < k; ++i) x(i) = l_(k, i);
    } else {
      for (Eigen::Index i = 0; i < k; ++i) x(i) = f(order_[static_cast<std::size_t>(i)]);
      ForwardSolve(k, x.data());
    }
    BackSolve(k, x.data());
    s.setZero();
    for (Eigen::Index i = 0; i < k; ++i) s(order_[static_cast<std::size_t>(i)]) = x(i);
  }

 private:
  // The plain substitutions on the leading k x k factor (Eigen's triangular solvers cost several
  // times the arithmetic at these sizes, k <= ~50, one solve per variable that joins).
  // L y = b in place, column by column.
  void ForwardSolve(Eigen::Index k, double* __restrict x) const {
    for (Eigen::Index i = 0; i < k; ++i) {
      const double* __restrict column = l_.col(i).data();
      x[i] /= column[i];
      const double x_i = x[i];
      for (Eigen::Index j = i + 1; j < k; ++j) x[j] -= column[j] * x_i;
    }
  }
  // L' x = y in place, row by row of L' (the columns of L).
  void BackSolve(Eigen::Index k, double* x) const {
    for (Eigen::Index i = k - 1; i >= 0; --i) {
      const double* column = l_.col(i).data();
      double sum = x[i];
      for (Eigen::Index j = i + 1; j < k; ++j) sum -= column[j] * x[j];
      x[i] = sum / column[i];
    }
  }

  Eigen::MatrixXd l_;
  Eigen::VectorXd work_;
  std::vector<Eigen::Index> order_;
  bool forward_solved_ = false;  // row |P| of L holds y of L y = f_P (AddAll)
};

}  // namespace

NonNegativeQpSolution SolveNonNegativeQp(const Eigen::MatrixXd& h, const Eigen::VectorXd& f,
                                         const Eigen::VectorXd& warm_start, double tolerance,
                                         int max_iterations) {
  const Eigen::Index n = f.size();
  if (h.rows() != n || h.cols() != n) {
    throw std::invalid_argument("SolveNonNegativeQp: H must be n x n with n = f.size()");
  }
  NonNegativeQpSolution out;
  out.v = Eigen::VectorXd::Zero(n);
  if (n == 0) {
    out.converged = true;
    return out;
  }
  if (max_iterations <= 0) max_iterations = static_cast<int>(3 * n + 10);
  std::vector<bool> free(static_cast<std::size_t>(n), false);
  FreeSetFactor factor(n);
  if (warm_start.size() == n) {
    std::vector<Eigen::Index> joining;
    joining.reserve(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) {
      const double w = warm_start(i);
      if (std::isfinite(w) && w > 0.0) joining.push_back(i);
    }
    if (!factor.AddAll(h, f, joining)) return out;  // not converged, at the feasible v = 0
    for (const Eigen::Index i : joining) {
      out.v(i) = warm_start(i);
      free[static_cast<std::size_t>(i)] = true;
    }
  }
  const double scale = std::max(f.cwiseAbs().maxCoeff(), 1e-300);
  bool first = true;
  for (int outer = 0; outer < max_iterations; ++outer) {
    out.iterations = outer + 1;
    if (!first) {
      // Optimality on the variables at zero (none: converged); else free the most negative
      // gradient.
      if (std::all_of(free.begin(), free.end(), [](bool is_free) { return is_free; })) {
        out.converged = true;
        return out;
      }
      const Eigen::VectorXd gradient = h * out.v - f;
      Eigen::Index best = -1;
      double most_negative = -tolerance * scale;
      for (Eigen::Index i = 0; i < n; ++i) {
        if (!free[static_cast<std::size_t>(i)] && gradient(i) < most_negative) {
          most_negative = gradient(i);
          best = i;
        }
      }
      if (best < 0) {
        out.converged = true;
        return out;
      }
      if (!factor.Add(h, best)) return out;
      free[static_cast<std::size_t>(best)] = true;
    }
    first = false;
    // Inner loop: move towards the free-set minimiser, dropping variables that reach zero.
    Eigen::VectorXd s(n);
    for (Eigen::Index inner = 0; inner <= n; ++inner) {
      factor.Solve(f, s);
      double alpha = 1.0;
      Eigen::Index blocking = -1;
      for (Eigen::Index i = 0; i < n; ++i) {
        if (!free[static_cast<std::size_t>(i)] || s(i) > 0.0) continue;
        const double denom = out.v(i) - s(i);
        const double a = denom > 0.0 ? out.v(i) / denom : 0.0;
        if (a < alpha) {
          alpha = a;
          blocking = i;
        }
      }
      if (blocking < 0) {
        out.v = s;
        break;
      }
      out.v += alpha * (s - out.v);
      for (Eigen::Index i = 0; i < n; ++i) {
        if (free[static_cast<std::size_t>(i)] && (i == blocking || out.v(i) <= 0.0)) {
          free[static_cast<std::size_t>(i)] = false;
          factor.Remove(i);
          out.v(i) = 0.0;
        }
      }
    }
  }
  return out;
}

}  // namespace curesim::control
