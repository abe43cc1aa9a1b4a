#pragma once
// The MPC's quadratic programme, built from a condensed prediction (paper Eqs. 27-31).
//
// Cost over the prediction horizon, with e_i = m_pred(k+1+i) - m_ref(k+1+i) (N-vectors):
//   V(z) = sum_{i=0}^{H_p-1} e_i' Q_i e_i  +  z' R z                                    (Eq. 27)
//   Q_i = diag(q_i) >= 0, zero outside the footprint F (X_i is zero there: z cannot move those
//         cells, so their weight would only add a constant),
//   R   = diag(r_um, r_xa, r_um, r_xa, ...) >= 0 (the same weights at every step of H_u).
// With m_pred(k+1+i) = f_i + X_i z (f_i the free response, X_i = sensitivity block row i, both of
// condensed_prediction.hpp), V(z) = 0.5 z' H z + g' z + c with                        (Eqs. 28-29)
//   H = 2 (sum_i X_i' Q_i X_i + R),   g = 2 sum_i X_i' Q_i (f_i - m_ref_i),
//   c = sum_i (f_i - m_ref_i)' Q_i (f_i - m_ref_i),
// so the QP's cost is V itself (the paper's G = 2 E' Q xi is g', and its H is half of ours).
//
// Constraints (Eqs. 29-31), i = 0 .. H_u-1, with U(k+i) = U(k-1) + sum_{l<=i} dU(l):
//   input      U_lo <= U(k+i) <= U_hi      (u_m in [0, u_max], x_a in [x_lo, x_hi])
//   increment  dU_lo <= dU(i) <= dU_hi     (e.g. dx_a in [v_min dt_c, v_max dt_c], power slew)
// The increment bounds and the input bounds at i = 0 form the box of z (the tighter of the two);
// the input bounds at i >= 1 are rows of C z <= d through the cumulative sum. Rows that no point of
// the box can violate (e.g. x_a >= x_lo while dx_a >= 0, or x_a <= x_hi far from the end) and rows
// of infinite limits are omitted, which keeps SLSQP's subproblem small. Beyond H_u the input is
// held, so U(k+H_u-1) covers the rest of the horizon.
// If U(k-1) already lies outside [U_lo, U_hi] (round-off at the end of a scan, a clipped plant
// input), that component's input bounds are widened to include U(k-1): the QP stays feasible
// whenever dU = 0 is an admissible increment, and it cannot worsen the violation.
//
// Cost O(|F| H_p H_u^2 + N H_p) with F the footprint (H from the factors of xi, mpc_qp.cpp); the
// spec's reference and weights are given on F only.

#include <Eigen/Dense>

#include "curesim/common/cpu_features.hpp"
#include "curesim/control/condensed_prediction.hpp"
#include "curesim/control/qp_problem.hpp"

namespace curesim::control {

struct MpcQpSpec {
  // On the footprint, |F| x H_p, row r for the cell CondensedPrediction::rows[r]:
  Eigen::MatrixXd reference;     // m_ref for steps k+1 .. k+H_p (normalised monomer)
  Eigen::MatrixXd state_weight;  // q_i, the diagonal of Q_i on F, in column i (>= 0)
  Eigen::Vector2d increment_weight = Eigen::Vector2d::Zero();  // (r_um, r_xa) of R (>= 0)
  SourceInput input_lower;                                     // (0, x_lo)
  SourceInput input_upper;                                     // (u_max, x_hi)
  SourceInput increment_lower;  // (du_m min, dx_a min) per control step
  SourceInput increment_upper;  // (du_m max, dx_a max) per control step
};

// Throws std::invalid_argument if the sizes of `spec` disagree with `prediction`. On
// common::FastestSimdPath(), or on `path` (common/cpu_features.hpp): the same numbers either way.
QpProblem BuildMpcQp(const CondensedPrediction& prediction, const MpcQpSpec& spec);
QpProblem BuildMpcQp(common::SimdPath path, const CondensedPrediction& prediction,
                     const MpcQpSpec& spec);

// The sums of BuildMpcQp's H on the footprint, K_ll'(r) = sum_{i=l}^{H_p-1} w_i(r) S_(i-l'+1)(r),
// i ascending, into k (|F|), from the weighted sums w_i = 2 q_i S_(i-l+1) (`weighted`, |F| x H_p,
// read from column l) and S (`sums`, CondensedPrediction::footprint_sums), on the path `path`
// (common/cpu_features.hpp; BuildMpcQp takes common::FastestSimdPath(), the same numbers either
// way).
void CostCoupling(common::SimdPath path, int l, int lp, const Eigen::ArrayXXd& weighted,
                  const Eigen::MatrixXd& sums, Eigen::ArrayXd& k);

// The 2 H_u x 2 H_u block lower-triangular matrix T of identities I_2 with
// [U(k); ...; U(k+H_u-1)] = [U(k-1); ...; U(k-1)] + T z: for cost terms on the inputs themselves.
Eigen::MatrixXd IncrementSummation(int control_horizon);
// [U(k); ...; U(k+H_u-1)] for the increments `z` applied from `previous_input`.
Eigen::VectorXd InputSequence(const SourceInput& previous_input, const Eigen::VectorXd& z);
// The warm start for the next step: [dU(1); ...; dU(H_u-1); 0], the tail of `z` moved up by one.
Eigen::VectorXd ShiftIncrements(const Eigen::VectorXd& z);

}  // namespace curesim::control
