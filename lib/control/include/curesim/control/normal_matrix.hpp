#pragma once
// The normal matrix H = G' G of a least-squares fit (G: m rows of data x n variables), as the
// whole-scan plan forms it (scan_plan.hpp), at about half the cost of the dense product: the lower
// triangle in register tiles of 4 x 4 (two SSE2 pairs of rows by four columns), mirrored. Every
// entry is summed over k = 0 .. m - 1 in order, so H is exactly symmetric; it differs from Eigen's
// g.transpose() * g only by the order of summation (round-off, at most about m eps of the entry
// for the non-negative G of the plan).

#include <Eigen/Dense>

namespace curesim::control {

Eigen::MatrixXd NormalMatrix(const Eigen::MatrixXd& g);

}  // namespace curesim::control
