#pragma once
// Condensed (batch) prediction of the linearised cure model over the horizon (paper Eqs. 21-26).
//
// Decision vector: the input increments over the control horizon H_u,
//   z = [dU(0); dU(1); ...; dU(H_u-1)],   dU(l) = (du_m(l), dx_a(l)),   z in R^(2 H_u),
// applied from the previous input U(k-1) and held beyond the control horizon:
//   U(k+i) = U(k-1) + sum_{l=0}^{min(i, H_u-1)} dU(l),   i = 0 .. H_p-1.
// The linear model m(k+i+1) = A m(k+i) + B (U(k+i) - U0) of reduced_cure_model.hpp, stepped H_p
// times from m(k), gives (p-th powers of the diagonal A taken element-wise)
//   m(k+1+i) = a^(i+1) o m(k)  +  S_(i+1) o (B d)  +  sum_{l=0}^{min(i, H_u-1)} diag(S_(i-l+1)) B
//   dU(l) S_n = sum_{p=0}^{n-1} a^p,    d = U(k-1) - U0.
// Stacked over i = 0 .. H_p-1 this is Eq. 24 with an affine term,
//   M_pred = gamma m(k) + c + xi z,
//   gamma block i = A^(i+1)  (Eq. 25),   xi block (i, l) = diag(S_(i-l+1)) B for l <= i, else 0
//   (Eq. 26: S_1 B = B, S_2 B = (A + I) B, ...),   c block i = S_(i+1) o (B d).
// c vanishes when the model is linearised about the previous input (U0 = U(k-1), the paper's case).
//
// Cost: A is diagonal and B is zero outside the footprint F, so xi is stored as the factors of its
// blocks on F and everything is O(N H_p + |F| H_p H_u); no N x N matrix is ever formed.

#include <Eigen/Dense>
#include <vector>

#include "curesim/common/cpu_features.hpp"
#include "curesim/control/reduced_cure_model.hpp"

namespace curesim::control {

struct CondensedPrediction {
  int prediction_horizon = 0;                        // H_p
  int control_horizon = 0;                           // H_u
  SourceInput previous_input = SourceInput::Zero();  // U(k-1)
  // N x H_p; column i is the prediction of m(k+1+i) at z = 0: gamma m(k) + c.
  Eigen::MatrixXd free_response;
  // The footprint F: the only rows in which xi is non-zero, ascending.
  std::vector<Eigen::Index> rows;
  // The factors of xi's blocks on F, block (i, l) = diag(S_(i-l+1)) B_F (l <= i): B on F (|F| x 2)
  // and S_1 .. S_(H_p) on F (|F| x H_p, column n the S_(n+1)).
  Eigen::MatrixXd footprint_b;
  Eigen::MatrixXd footprint_sums;

  Eigen::Index num_cells() const { return free_response.rows(); }
  Eigen::Index num_variables() const { return 2 * control_horizon; }

  // Block row i of xi restricted to F (|F| x 2 H_u), formed from the factors.
  Eigen::MatrixXd Sensitivity(int i) const;
  // Sensitivity(i) * z on F into `product` (|F|), without forming the block: for a finite z, each
  // entry the same products summed over the columns in order from 0, as Eigen's product with the
  // block sums them, so the same numbers; on common::FastestSimdPath(), or on `path`
  // (common/cpu_features.hpp), the same numbers either way.
  void SensitivityTimes(int i, const Eigen::VectorXd& z, Eigen::VectorXd& product) const;
  void SensitivityTimes(common::SimdPath path, int i, const Eigen::VectorXd& z,
                        Eigen::VectorXd& product) const;
  // N x H_p predictions m(k+1 .. k+H_p) for the increments `z` (2 H_u); the stacked M_pred of
  // Eq. 24 is its column-major vectorisation.
  Eigen::MatrixXd Predict(const Eigen::VectorXd& z) const;
  // The dense xi of Eq. 26 (N H_p x 2 H_u), for tests and inspection.
  Eigen::MatrixXd DenseSensitivity() const;
};

// Throws std::invalid_argument unless 1 <= H_u <= H_p and the sizes agree with `model`. On
// common::FastestSimdPath(), or on `path` (common/cpu_features.hpp): the same numbers either way.
CondensedPrediction Condense(const LinearCureModel& model, const Eigen::VectorXd& monomer,
                             const SourceInput& previous_input, int prediction_horizon,
                             int control_horizon);
CondensedPrediction Condense(common::SimdPath path, const LinearCureModel& model,
                             const Eigen::VectorXd& monomer, const SourceInput& previous_input,
                             int prediction_horizon, int control_horizon);

}  // namespace curesim::control
