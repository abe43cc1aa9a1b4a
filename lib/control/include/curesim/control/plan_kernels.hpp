#pragma once
// The plan's inner loops that run in AVX registers where the processor has AVX2
// (common/cpu_features.hpp), with the path as a parameter so that a test can compare either to
// the scalar formula exactly (NormalMatrix, the other, is in normal_matrix.hpp). Compiled without
// FMA: the same numbers on either path.

#include <Eigen/Dense>

#include "curesim/common/cpu_features.hpp"

namespace curesim::control {

// What BleachedColumn carries over the m cells from one variable to the next (beta, half_before,
// dose), and its scratch for the exps (m entries each, of no meaning between calls).
struct BleachingState {
  double* beta;
  double* half_before;
  double* dose;
  double* exp_argument;
  Eigen::Index* exp_chunk;
};

// One variable of ScanPlanner::Exposures over its m fitted cells, from its dose d on each:
//   exponent = a (half_before + d / 2),   beta *= ExpOfSmall(-exponent),   half_before = d / 2,
// then beta = exp(-a (dose + d / 2)) at the first variable and wherever exponent exceeds
// kSmallBleachExponent (scan_plan.hpp), then dose += d and column = root_eta shape beta.
void BleachedColumn(common::SimdPath path, Eigen::Index m, double a, bool first_variable,
                    const double* d, const double* shape, const double* root_eta,
                    const BleachingState& state, double* column);

// A segment's tables over the fitted cells: eta, the segment's amplitude u and density rho, and
// the increments over the segment of d0 atan and of the integral of K^2 (ScanPlanner's tables at
// its end less those at its start).
struct SegmentTables {
  const double* eta;
  double u;
  double rho;
  const double* square_increment;
  const double* atan_increment;
};

// Consecutive segments, their columns `column_stride` apart (G's columns).
struct SegmentList {
  const SegmentTables* segments;
  Eigen::Index count;
  Eigen::Index column_stride;
};

// BleachedColumn for each segment in turn (first_variable for the first one only), its d and shape
// formed cell by cell in the same pass:
//   d = eta u rho square_increment,   shape = atan_increment   (products left to right).
void BleachedSegmentColumns(common::SimdPath path, Eigen::Index m, double a, bool first_variable,
                            const SegmentList& segments, const double* root_eta,
                            const BleachingState& state, double* columns);

// Column c of the factor of SolveNonNegativeQp's free set below its diagonal, on rows c + 1 ..
// k_all - 1 that hold H_ck: L_kc = (H_ck - sum_(t<c) L_ct L_kt, t ascending) / L_cc. The rows are
// taken a vector register at a time, so that the last may run up to kFactorColumnOverrun rows past
// k_all: l has that many rows more, which it may overwrite (with numbers where they held numbers).
inline constexpr Eigen::Index kFactorColumnOverrun = 3;
void FactorColumn(common::SimdPath path, Eigen::MatrixXd& l, Eigen::Index c, Eigen::Index k_all);

}  // namespace curesim::control
