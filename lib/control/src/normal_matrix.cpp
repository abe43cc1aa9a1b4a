// G' G summed as Eigen's dense product sums it (see the header).
#include "curesim/control/normal_matrix.hpp"

namespace curesim::control {
namespace {

// The dense product sums a depth of up to 504 in one pass with a 32 KiB L1 data cache.
constexpr Eigen::Index kMaxDepthInOnePass = 500;

// Two doubles, one SSE2 register.
using Pair = double __attribute__((vector_size(16)));

Pair LoadPair(const double* p) {
  Pair x;
  __builtin_memcpy(&x, p, sizeof x);
  return x;
}

// Rows i0 .. i0 + 2 P - 1 and columns j0 .. j0 + Q - 1 of G'G, each entry summed over k in order;
// `gt` is G' (n x m, column k the row k of G).
template <int P, int Q>
void NormalTile(const Eigen::MatrixXd& gt, Eigen::Index i0, Eigen::Index j0, Eigen::MatrixXd& h) {
  const Eigen::Index n = gt.rows();
  Pair sum[P][Q] = {};
  const double* a = gt.data() + i0;
  const double* b = gt.data() + j0;
  for (Eigen::Index k = 0; k < gt.cols(); ++k, a += n, b += n) {
    Pair x[P];
    for (int p = 0; p < P; ++p) x[p] = LoadPair(a + 2 * p);
    for (int q = 0; q < Q; ++q) {
      const Pair y = {b[q], b[q]};
      for (int p = 0; p < P; ++p) sum[p][q] += x[p] * y;
    }
  }
  for (int q = 0; q < Q; ++q) {
    for (int p = 0; p < P; ++p) {
      h(i0 + 2 * p, j0 + q) = sum[p][q][0];
      h(i0 + 2 * p + 1, j0 + q) = sum[p][q][1];
    }
  }
}

// Rows r, r + 1 and columns j0 .. j0 + 3: the even and the odd k of the first 8 floor(m / 8)
// apart, added, then the other k in order.
void NormalPairSplit(const Eigen::MatrixXd& gt, Eigen::Index r, Eigen::Index j0,
                     Eigen::MatrixXd& h) {
  const Eigen::Index n = gt.rows();
  const Eigen::Index m = gt.cols();
  Pair even[4] = {};
  Pair odd[4] = {};
  const double* a = gt.data() + r;
  const double* b = gt.data() + j0;
  Eigen::Index k = 0;
  for (; k < m / 8 * 8; k += 2, a += 2 * n, b += 2 * n) {
    const Pair x_even = LoadPair(a);
    const Pair x_odd = LoadPair(a + n);
    for (int q = 0; q < 4; ++q) {
      const Pair y_even = {b[q], b[q]};
      const Pair y_odd = {b[n + q], b[n + q]};
      even[q] += x_even * y_even;
      odd[q] += x_odd * y_odd;
    }
  }
  for (int q = 0; q < 4; ++q) even[q] += odd[q];
  for (; k < m; ++k, a += n, b += n) {
    const Pair x = LoadPair(a);
    for (int q = 0; q < 4; ++q) {
      const Pair y = {b[q], b[q]};
      even[q] += x * y;
    }
  }
  for (int q = 0; q < 4; ++q) {
    h(r, j0 + q) = even[q][0];
    h(r + 1, j0 + q) = even[q][1];
  }
}

// Entry (i, j), summed over k in order.
double NormalEntry(const Eigen::MatrixXd& gt, Eigen::Index i, Eigen::Index j) {
  double sum = 0.0;
  for (Eigen::Index k = 0; k < gt.cols(); ++k) sum += gt(i, k) * gt(j, k);
  return sum;
}

template <int Q>
void NormalRemainderColumns(const Eigen::MatrixXd& gt, Eigen::Index j0, Eigen::MatrixXd& h) {
  const Eigen::Index n = gt.rows();
  for (Eigen::Index i0 = 0; i0 + 2 <= n; i0 += 2) NormalTile<1, Q>(gt, i0, j0, h);
  if (n % 2 == 1) {
    for (Eigen::Index j = j0; j < n; ++j) h(n - 1, j) = NormalEntry(gt, n - 1, j);
  }
}

}  // namespace

Eigen::MatrixXd NormalMatrix(const Eigen::MatrixXd& g) {
  const Eigen::Index n = g.cols();
  const Eigen::Index m = g.rows();
  // Where the dense product takes another path: a dot product (n = 1), the coefficient-wise
  // product of small sizes, a depth cut into blocks (over 504 with a 32 KiB L1 cache).
  if (n < 2 || 2 * n + m < 20 || m > kMaxDepthInOnePass) return g.transpose() * g;
  const Eigen::MatrixXd gt = g.transpose();
  Eigen::MatrixXd h(n, n);
  const Eigen::Index tiled = n / 4 * 4;  // R
  for (Eigen::Index j0 = 0; j0 < tiled; j0 += 4) {
    // The lower part of the block column, from its diagonal tile down.
    Eigen::Index i0 = j0;
    for (; i0 + 4 <= tiled; i0 += 4) NormalTile<2, 4>(gt, i0, j0, h);
    for (; i0 + 2 <= tiled; i0 += 2) NormalTile<1, 4>(gt, i0, j0, h);
    if (n - tiled >= 2) NormalPairSplit(gt, tiled, j0, h);
    if ((n - tiled) % 2 == 1) {
      for (Eigen::Index j = j0; j < j0 + 4; ++j) h(n - 1, j) = NormalEntry(gt, n - 1, j);
    }
    // Its upper part, the mirror of rows j0 .. j0 + 3 left of the diagonal tile.
    if (j0 > 0) h.block(0, j0, j0, 4) = h.block(j0, 0, 4, j0).transpose();
  }
  // The columns past R, every row.
  switch (n - tiled) {
    case 1:
      NormalRemainderColumns<1>(gt, tiled, h);
      break;
    case 2:
      NormalRemainderColumns<2>(gt, tiled, h);
      break;
    case 3:
      NormalRemainderColumns<3>(gt, tiled, h);
      break;
    default:
      break;
  }
  return h;
}

}  // namespace curesim::control
