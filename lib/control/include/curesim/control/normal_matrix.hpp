#pragma once
// The normal matrix H = G' G of a least-squares fit (G: m rows of data x n variables), as the
// whole-scan plan forms it (scan_plan.hpp), at about a quarter of the cost of the dense product:
// the lower triangle in register tiles of 12 x 4 (three AVX registers of four rows by four columns;
// 6 x 4 on a processor without AVX2, three SSE2 pairs each), mirrored. Every entry is summed over
// k = 0 .. m - 1 in order, whatever the kernel, so H is exactly symmetric and the same on every
// processor; it differs from Eigen's g.transpose() * g only by the order of summation (round-off,
// at most about m eps of the entry for the non-negative G of the plan).

#include <Eigen/Dense>

#include "curesim/common/cpu_features.hpp"

namespace curesim::control {

Eigen::MatrixXd NormalMatrix(const Eigen::MatrixXd& g);

// NormalMatrix on the path `path` (the one above takes common::FastestSimdPath()).
Eigen::MatrixXd NormalMatrix(const Eigen::MatrixXd& g, common::SimdPath path);

}  // namespace curesim::control
