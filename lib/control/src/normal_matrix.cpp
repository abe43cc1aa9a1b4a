// G' G from its lower triangle in register tiles (see the header).
#include "curesim/control/normal_matrix.hpp"

namespace curesim::control {
namespace {

// Four doubles: one AVX register, or two SSE2 registers where the compiler targets SSE2 alone.
using Quad = double __attribute__((vector_size(32)));
constexpr Eigen::Index kQuad = 4;

// Rows i0 .. i0 + 4 P - 1 and columns j0 .. j0 + 3 of G'G, each entry summed over k in order;
// `gt` is G' with its rows padded by zeros to a multiple of 4 (column k the row k of G). Only
// the rows below n are stored.
template <int P>
inline __attribute__((always_inline)) void NormalTile(const Eigen::MatrixXd& gt, Eigen::Index n,
                                                      Eigen::Index i0, Eigen::Index j0,
                                                      Eigen::MatrixXd& h) {
  const Eigen::Index stride = gt.rows();
  Quad sum[P][kQuad] = {};
  const double* a = gt.data() + i0;
  const double* b = gt.data() + j0;
  for (Eigen::Index k = 0; k < gt.cols(); ++k, a += stride, b += stride) {
    Quad x[P];
    for (int p = 0; p < P; ++p) __builtin_memcpy(&x[p], a + kQuad * p, sizeof x[p]);
    for (int q = 0; q < kQuad; ++q) {
      const Quad y = {b[q], b[q], b[q], b[q]};
      for (int p = 0; p < P; ++p) sum[p][q] += x[p] * y;
    }
  }
  for (int q = 0; q < kQuad && j0 + q < n; ++q) {
    for (int p = 0; p < P; ++p) {
      for (int lane = 0; lane < kQuad && i0 + kQuad * p + lane < n; ++lane) {
        h(i0 + kQuad * p + lane, j0 + q) = sum[p][q][lane];
      }
    }
  }
}

// The lower triangle of G'G by tiles of 4 P x 4 (then 4 x 4 at the bottom), mirrored. P = 2 with
// AVX's sixteen registers of four (eight accumulators), P = 1 on SSE2 alone, where eight
// accumulators of four would fill all sixteen registers of two. The tiling changes no entry: each
// is the same sum over k in order.
template <int P>
inline __attribute__((always_inline)) void NormalTiles(const Eigen::MatrixXd& gt, Eigen::Index n,
                                                       Eigen::MatrixXd& h) {
  for (Eigen::Index j0 = 0; j0 < n; j0 += kQuad) {
    Eigen::Index i0 = j0;
    for (; i0 + kQuad * P <= n; i0 += kQuad * P) NormalTile<P>(gt, n, i0, j0, h);
    for (; i0 < n; i0 += kQuad) NormalTile<1>(gt, n, i0, j0, h);
  }
  for (Eigen::Index j = 1; j < n; ++j) {
    for (Eigen::Index i = 0; i < j; ++i) h(i, j) = h(j, i);
  }
}

__attribute__((target("avx2"))) void NormalTilesAvx2(const Eigen::MatrixXd& gt, Eigen::Index n,
                                                     Eigen::MatrixXd& h) {
  NormalTiles<2>(gt, n, h);
}

void NormalTilesSse2(const Eigen::MatrixXd& gt, Eigen::Index n, Eigen::MatrixXd& h) {
  NormalTiles<1>(gt, n, h);
}

}  // namespace

Eigen::MatrixXd NormalMatrix(const Eigen::MatrixXd& g, NormalKernel kernel) {
  const Eigen::Index n = g.cols();
  const Eigen::Index padded = (n + kQuad - 1) / kQuad * kQuad;
  Eigen::MatrixXd gt(padded, g.rows());
  gt.topRows(n) = g.transpose();
  gt.bottomRows(padded - n).setZero();
  Eigen::MatrixXd h(n, n);
  if (kernel == NormalKernel::kAvx2) {
    NormalTilesAvx2(gt, n, h);
  } else {
    NormalTilesSse2(gt, n, h);
  }
  return h;
}

Eigen::MatrixXd NormalMatrix(const Eigen::MatrixXd& g) {
  return NormalMatrix(g, HasAvx2() ? NormalKernel::kAvx2 : NormalKernel::kSse2);
}

}  // namespace curesim::control
