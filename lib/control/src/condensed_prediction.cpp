#include "curesim/control/condensed_prediction.hpp"

#include <stdexcept>
#include <string>

#include "curesim/common/cpu_features.hpp"

namespace curesim::control {

Eigen::MatrixXd CondensedPrediction::Sensitivity(int i) const {
  const auto f = static_cast<Eigen::Index>(rows.size());
  Eigen::MatrixXd block = Eigen::MatrixXd::Zero(f, num_variables());
  for (int l = 0; l <= i && l < control_horizon; ++l) {
    block.middleCols(2 * l, 2) = footprint_sums.col(i - l).asDiagonal() * footprint_b;
  }
  return block;
}

namespace {

// SensitivityTimes' blocks l = 0 .. min(i, H_u - 1), column by column from 0, as the product with
// the block sums them; the blocks beyond l = i add zeros (times a finite z), which leave every
// partial sum as it is (started at +0, it is never -0). One plain loop per block for both of its
// columns: each entry the same two sums in the same order. The loop vectorises across the cells
// (in AVX registers in the AVX2 variant; no FMA, so the same numbers either way).
inline __attribute__((always_inline)) void SensitivityLoops(const CondensedPrediction& p, int i,
                                                            const Eigen::VectorXd& z,
                                                            Eigen::VectorXd& product) {
  const auto f = static_cast<Eigen::Index>(p.rows.size());
  product.setZero(f);
  double* __restrict out = product.data();
  const double* __restrict b_u = p.footprint_b.col(0).data();
  const double* __restrict b_x = p.footprint_b.col(1).data();
  for (int l = 0; l <= i && l < p.control_horizon; ++l) {
    const double* __restrict s = p.footprint_sums.col(i - l).data();
    const double z_u = z(2 * l);
    const double z_x = z(2 * l + 1);
    for (Eigen::Index r = 0; r < f; ++r) {
      out[r] += (s[r] * b_u[r]) * z_u;
      out[r] += (s[r] * b_x[r]) * z_x;
    }
  }
}

__attribute__((target("avx2"))) void SensitivityAvx2(const CondensedPrediction& p, int i,
                                                     const Eigen::VectorXd& z,
                                                     Eigen::VectorXd& product) {
  SensitivityLoops(p, i, z, product);
}

void SensitivitySse2(const CondensedPrediction& p, int i, const Eigen::VectorXd& z,
                     Eigen::VectorXd& product) {
  SensitivityLoops(p, i, z, product);
}

// The free response's columns f_i = a o f_(i-1) + offset, f_(-1) = m(k), each entry a * f + offset
// as the array expression forms it: a plain loop per column that vectorises across the cells (AVX
// registers in the AVX2 variant; no FMA, so the same numbers either way).
inline __attribute__((always_inline)) void FreeResponseLoops(const Eigen::VectorXd& a,
                                                             const Eigen::VectorXd& monomer,
                                                             const Eigen::VectorXd& offset,
                                                             Eigen::MatrixXd& free_response) {
  const Eigen::Index n = free_response.rows();
  const double* __restrict a_j = a.data();
  const double* __restrict c_j = offset.data();
  const double* previous = monomer.data();
  for (Eigen::Index i = 0; i < free_response.cols(); ++i) {
    double* __restrict column = free_response.col(i).data();
    const double* __restrict before = previous;
    for (Eigen::Index j = 0; j < n; ++j) column[j] = a_j[j] * before[j] + c_j[j];
    previous = column;
  }
}

__attribute__((target("avx2"))) void FreeResponseAvx2(const Eigen::VectorXd& a,
                                                      const Eigen::VectorXd& monomer,
                                                      const Eigen::VectorXd& offset,
                                                      Eigen::MatrixXd& free_response) {
  FreeResponseLoops(a, monomer, offset, free_response);
}

void FreeResponseSse2(const Eigen::VectorXd& a, const Eigen::VectorXd& monomer,
                      const Eigen::VectorXd& offset, Eigen::MatrixXd& free_response) {
  FreeResponseLoops(a, monomer, offset, free_response);
}

}  // namespace

void CondensedPrediction::SensitivityTimes(int i, const Eigen::VectorXd& z,
                                           Eigen::VectorXd& product) const {
  SensitivityTimes(common::FastestSimdPath(), i, z, product);
}

void CondensedPrediction::SensitivityTimes(common::SimdPath path, int i, const Eigen::VectorXd& z,
                                           Eigen::VectorXd& product) const {
  (path == common::SimdPath::kAvx2 ? SensitivityAvx2 : SensitivitySse2)(*this, i, z, product);
}

Eigen::MatrixXd CondensedPrediction::Predict(const Eigen::VectorXd& z) const {
  if (z.size() != num_variables()) {
    throw std::invalid_argument("CondensedPrediction::Predict: z has " + std::to_string(z.size()) +
                                " entries, expected " + std::to_string(num_variables()));
  }
  Eigen::MatrixXd prediction = free_response;
  for (int i = 0; i < prediction_horizon; ++i) {
    const Eigen::VectorXd delta = Sensitivity(i) * z;
    for (std::size_t r = 0; r < rows.size(); ++r) prediction(rows[r], i) += delta(r);
  }
  return prediction;
}

Eigen::MatrixXd CondensedPrediction::DenseSensitivity() const {
  const Eigen::Index n = num_cells();
  Eigen::MatrixXd xi = Eigen::MatrixXd::Zero(n * prediction_horizon, num_variables());
  for (int i = 0; i < prediction_horizon; ++i) {
    const Eigen::MatrixXd block = Sensitivity(i);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      xi.row(i * n + rows[r]) = block.row(static_cast<Eigen::Index>(r));
    }
  }
  return xi;
}

CondensedPrediction Condense(const LinearCureModel& model, const Eigen::VectorXd& monomer,
                             const SourceInput& previous_input, int prediction_horizon,
                             int control_horizon) {
  return Condense(common::FastestSimdPath(), model, monomer, previous_input, prediction_horizon,
                  control_horizon);
}

CondensedPrediction Condense(common::SimdPath path, const LinearCureModel& model,
                             const Eigen::VectorXd& monomer, const SourceInput& previous_input,
                             int prediction_horizon, int control_horizon) {
  const Eigen::Index n = model.a.size();
  if (control_horizon < 1 || prediction_horizon < control_horizon) {
    throw std::invalid_argument("Condense: horizons H_p = " + std::to_string(prediction_horizon) +
                                ", H_u = " + std::to_string(control_horizon) +
                                " must satisfy 1 <= H_u <= H_p");
  }
  if (model.b.rows() != n || model.b.cols() != 2 || monomer.size() != n) {
    throw std::invalid_argument("Condense: A has " + std::to_string(n) + " cells, B is " +
                                std::to_string(model.b.rows()) + " x " +
                                std::to_string(model.b.cols()) + ", m(k) has " +
                                std::to_string(monomer.size()) + " cells");
  }
  // The footprint must hold every non-zero row of B, or the sparse xi would drop them.
  Eigen::VectorXd outside = model.b.rowwise().lpNorm<Eigen::Infinity>();
  for (const Eigen::Index j : model.footprint) {
    if (j < 0 || j >= n) throw std::invalid_argument("Condense: footprint index out of range");
    outside(j) = 0.0;
  }
  if (outside.maxCoeff() != 0.0) {
    throw std::invalid_argument("Condense: B has non-zero rows outside the footprint");
  }

  const int hp = prediction_horizon;
  const int hu = control_horizon;
  CondensedPrediction p;
  p.prediction_horizon = hp;
  p.control_horizon = hu;
  p.previous_input = previous_input;
  p.rows = model.footprint;

  // gamma m(k) + c by the recursion f_i = a o f_(i-1) + B d, f_(-1) = m(k).
  const Eigen::VectorXd offset = model.b * (previous_input - model.input_point);
  p.free_response.resize(n, hp);
  (path == common::SimdPath::kAvx2 ? FreeResponseAvx2 : FreeResponseSse2)(model.a, monomer, offset,
                                                                          p.free_response);

  // S_n = sum_{p<n} a^p on the footprint, columns n = 1 .. H_p.
  const auto f = static_cast<Eigen::Index>(p.rows.size());
  Eigen::VectorXd a_f(f);
  Eigen::MatrixXd b_f(f, 2);
  for (Eigen::Index r = 0; r < f; ++r) {
    a_f(r) = model.a(p.rows[r]);
    b_f.row(r) = model.b.row(p.rows[r]);
  }
  Eigen::MatrixXd sums(f, hp);
  sums.col(0).setOnes();
  for (int k = 1; k < hp; ++k) sums.col(k) = (1.0 + a_f.array() * sums.col(k - 1).array()).matrix();

  p.footprint_b = std::move(b_f);
  p.footprint_sums = std::move(sums);
  return p;
}

}  // namespace curesim::control
