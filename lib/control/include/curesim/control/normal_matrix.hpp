#pragma once
// The normal matrix H = G' G of a least-squares fit (G: m rows of data x n variables, m >= n), as
// the whole-scan plan forms it (scan_plan.hpp), at about half the cost of the dense product:
// the lower triangle, mirrored.
//
// Bit for bit it is Eigen's dense product `g.transpose() * g` on the default x86-64 build (SSE2,
// no FMA: Eigen 3.4's gebp kernel with 4 x 4 register tiles of 2-double packets), so that the plan
// did not change when this replaced it. Each entry H_ij = sum_k G_ki G_kj is summed over k in
// order, except, when n mod 4 >= 2, rows R and R + 1 (R = 4 floor(n / 4)) left of column R, which
// that kernel's one-packet rows sum as the even and the odd k of the first 8 floor(m / 8) apart,
// added, then the rest in order; their mirror entries (columns R, R + 1, which it sums in order)
// are summed in order too, so H is symmetric but for those entries' last bits, as the dense product
// is. Where the dense product takes another path (n = 1, tiny sizes, m > 500) it is used itself.

#include <Eigen/Dense>

namespace curesim::control {

Eigen::MatrixXd NormalMatrix(const Eigen::MatrixXd& g);

}  // namespace curesim::control
