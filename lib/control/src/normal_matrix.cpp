// G' G from its lower triangle in register tiles (see the header).
#include "curesim/control/normal_matrix.hpp"

namespace curesim::control {
namespace {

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

// Entry (i, j), summed over k in order.
double NormalEntry(const Eigen::MatrixXd& gt, Eigen::Index i, Eigen::Index j) {
  double sum = 0.0;
  for (Eigen::Index k = 0; k < gt.cols(); ++k) sum += gt(i, k) * gt(j, k);
  return sum;
}

}  // namespace

Eigen::MatrixXd NormalMatrix(const Eigen::MatrixXd& g) {
  const Eigen::Index n = g.cols();
  const Eigen::MatrixXd gt = g.transpose();
  Eigen::MatrixXd h(n, n);
  const Eigen::Index tiled = n / 4 * 4;
  for (Eigen::Index j0 = 0; j0 < tiled; j0 += 4) {
    // The lower part of the block column, from its diagonal tile down.
    Eigen::Index i0 = j0;
    for (; i0 + 4 <= n; i0 += 4) NormalTile<2, 4>(gt, i0, j0, h);
    for (; i0 + 2 <= n; i0 += 2) NormalTile<1, 4>(gt, i0, j0, h);
    if (i0 < n) {
      for (Eigen::Index j = j0; j < j0 + 4; ++j) h(n - 1, j) = NormalEntry(gt, n - 1, j);
    }
    // Its upper part, the mirror of rows j0 .. j0 + 3 left of the diagonal tile.
    if (j0 > 0) h.block(0, j0, j0, 4) = h.block(j0, 0, 4, j0).transpose();
  }
  // The corner past the last whole tile (n mod 4 columns): its lower triangle entry by entry, and
  // the mirror of the rows below the tiles.
  for (Eigen::Index j = tiled; j < n; ++j) {
    for (Eigen::Index i = j; i < n; ++i) h(j, i) = h(i, j) = NormalEntry(gt, i, j);
  }
  if (tiled < n)
    h.block(0, tiled, tiled, n - tiled) = h.block(tiled, 0, n - tiled, tiled).transpose();
  return h;
}

}  // namespace curesim::control
