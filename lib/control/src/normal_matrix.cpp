// G' G from its lower triangle in register tiles (see the header).
#include "curesim/control/normal_matrix.hpp"

#include <immintrin.h>

namespace curesim::control {
namespace {

// Two doubles, one SSE2 register; four, one AVX register.
using Pair = double __attribute__((vector_size(16)));
using Quad = double __attribute__((vector_size(32)));
constexpr Eigen::Index kTileColumns = 4;
constexpr Eigen::Index kRowPadding = 4;  // `gt`'s rows, a multiple of every tile's height

// The four columns' sums of L rows i .. i + L - 1 (one register each) into row i + l, columns
// j0 .. j0 + 3 of h for each lane l: the tile's mirror above the diagonal, transposed in registers.
inline __attribute__((always_inline)) void StoreTransposed(const Quad (&s)[kTileColumns],
                                                           Eigen::Index i, Eigen::Index j0,
                                                           Eigen::MatrixXd& h) {
  const Quad t0 = __builtin_shufflevector(s[0], s[1], 0, 4, 2, 6);
  const Quad t1 = __builtin_shufflevector(s[0], s[1], 1, 5, 3, 7);
  const Quad t2 = __builtin_shufflevector(s[2], s[3], 0, 4, 2, 6);
  const Quad t3 = __builtin_shufflevector(s[2], s[3], 1, 5, 3, 7);
  const Quad rows[4] = {
      __builtin_shufflevector(t0, t2, 0, 1, 4, 5), __builtin_shufflevector(t1, t3, 0, 1, 4, 5),
      __builtin_shufflevector(t0, t2, 2, 3, 6, 7), __builtin_shufflevector(t1, t3, 2, 3, 6, 7)};
  for (int lane = 0; lane < 4; ++lane) __builtin_memcpy(&h(j0, i + lane), &rows[lane], 32);
}

inline __attribute__((always_inline)) void StoreTransposed(const Pair (&s)[kTileColumns],
                                                           Eigen::Index i, Eigen::Index j0,
                                                           Eigen::MatrixXd& h) {
  for (int lane = 0; lane < 2; ++lane) {
    for (int q = 0; q < kTileColumns; q += 2) {
      const Pair row = lane == 0 ? __builtin_shufflevector(s[q], s[q + 1], 0, 2)
                                 : __builtin_shufflevector(s[q], s[q + 1], 1, 3);
      __builtin_memcpy(&h(j0 + q, i + lane), &row, sizeof row);
    }
  }
}

// Rows i0 .. i0 + L P - 1 (L the lanes of Vector) and columns j0 .. j0 + 3 of G'G, each entry
// summed over k in order, and their mirror, columns i0 .. of rows j0 .. j0 + 3 (the same sums:
// each product G_ki G_kj is G_kj G_ki); `gt` is G' with its rows padded by zeros to a multiple of
// 4 (column k the row k of G). Only the entries of rows and columns below n are stored.
template <typename Vector, int P>
inline __attribute__((always_inline)) void NormalTile(const Eigen::MatrixXd& gt, Eigen::Index n,
                                                      Eigen::Index i0, Eigen::Index j0,
                                                      Eigen::MatrixXd& h) {
  constexpr int kLanes = sizeof(Vector) / sizeof(double);
  const Eigen::Index stride = gt.rows();
  Vector sum[P][kTileColumns];
  for (int p = 0; p < P; ++p) {
    for (int q = 0; q < kTileColumns; ++q) sum[p][q] = Vector{};  // in registers, not by memset
  }
  // Column k of `gt` from row i0, its rows from j0 at an offset from there: one pointer to
  // advance, and a count down to zero, for the loop's few instructions besides the sums.
  const double* a = gt.data() + i0;
  const Eigen::Index b_offset = j0 - i0;
  for (Eigen::Index k = gt.cols(); k > 0; --k, a += stride) {
    Vector x[P];
    for (int p = 0; p < P; ++p) __builtin_memcpy(&x[p], a + kLanes * p, sizeof x[p]);
    for (int q = 0; q < kTileColumns; ++q) {
      const double y = a[b_offset + q];  // broadcast to every lane
      for (int p = 0; p < P; ++p) sum[p][q] += x[p] * y;
    }
  }
  // A tile within n stored by whole registers (its columns and its mirror's rows are contiguous in
  // h), one across it entry by entry.
  if (i0 + kLanes * P <= n && j0 + kTileColumns <= n) {
    for (int p = 0; p < P; ++p) {
      for (int q = 0; q < kTileColumns; ++q) {
        __builtin_memcpy(&h(i0 + kLanes * p, j0 + q), &sum[p][q], sizeof sum[p][q]);
      }
      StoreTransposed(sum[p], i0 + kLanes * p, j0, h);
    }
    return;
  }
  for (int q = 0; q < kTileColumns && j0 + q < n; ++q) {
    for (int p = 0; p < P; ++p) {
      for (int lane = 0; lane < kLanes && i0 + kLanes * p + lane < n; ++lane) {
        h(i0 + kLanes * p + lane, j0 + q) = sum[p][q][lane];
        h(j0 + q, i0 + kLanes * p + lane) = sum[p][q][lane];
      }
    }
  }
}

// The lower triangle of G'G by tiles of 3 L x 4 (three registers of L rows by four columns: twelve
// accumulators, as many as the registers hold besides a broadcast and a product) while more than
// 2 L rows are left, then one of 2 L x 4 or L x 4 rows, each into `gt`'s zero rows past n where
// they reach (their entries there not stored), each tile with its mirror. The tiling changes no
// entry: each is the same sum over k in order.
template <typename Vector>
inline __attribute__((always_inline)) void NormalTiles(const Eigen::MatrixXd& gt, Eigen::Index n,
                                                       Eigen::MatrixXd& h) {
  constexpr Eigen::Index kLanes = sizeof(Vector) / sizeof(double);
  const Eigen::Index padded = gt.rows();
  for (Eigen::Index j0 = 0; j0 < n; j0 += kTileColumns) {
    Eigen::Index i0 = j0;
    for (; n - i0 > 2 * kLanes && i0 + 3 * kLanes <= padded; i0 += 3 * kLanes) {
      NormalTile<Vector, 3>(gt, n, i0, j0, h);
    }
    for (; n - i0 > kLanes && i0 + 2 * kLanes <= padded; i0 += 2 * kLanes) {
      NormalTile<Vector, 2>(gt, n, i0, j0, h);
    }
    for (; i0 < n; i0 += kLanes) NormalTile<Vector, 1>(gt, n, i0, j0, h);
  }
}

// G' into the top rows of `gt` by blocks of 4 x 4 transposed in AVX registers (a copy: the same
// numbers as Eigen's transpose, at a third of its cost), the rest of G entry by entry.
__attribute__((target("avx2"))) void TransposeAvx2(const Eigen::MatrixXd& g, Eigen::MatrixXd& gt) {
  const Eigen::Index m = g.rows();
  const Eigen::Index n = g.cols();
  const Eigen::Index blocked_m = m / 4 * 4;
  const Eigen::Index blocked_n = n / 4 * 4;
  // Raw pointers and strides, so that the stores cannot be taken to move the matrices' own.
  const double* const g_data = g.data();
  double* const gt_data = gt.data();
  const Eigen::Index gt_stride = gt.rows();
  for (Eigen::Index j = 0; j < blocked_n; j += 4) {
    const double* from = g_data + j * m;  // G(0, j)
    double* to = gt_data + j;             // G'(j, 0)
    for (Eigen::Index k = 0; k < blocked_m; k += 4, from += 4, to += 4 * gt_stride) {
      // Columns j .. j + 3 of G on rows k .. k + 3, one register each ...
      const __m256d c0 = _mm256_loadu_pd(from);
      const __m256d c1 = _mm256_loadu_pd(from + m);
      const __m256d c2 = _mm256_loadu_pd(from + 2 * m);
      const __m256d c3 = _mm256_loadu_pd(from + 3 * m);
      const __m256d t0 = _mm256_unpacklo_pd(c0, c1);
      const __m256d t1 = _mm256_unpackhi_pd(c0, c1);
      const __m256d t2 = _mm256_unpacklo_pd(c2, c3);
      const __m256d t3 = _mm256_unpackhi_pd(c2, c3);
      // ... into rows k .. k + 3 of G, the columns of G'.
      _mm256_storeu_pd(to, _mm256_permute2f128_pd(t0, t2, 0x20));
      _mm256_storeu_pd(to + gt_stride, _mm256_permute2f128_pd(t1, t3, 0x20));
      _mm256_storeu_pd(to + 2 * gt_stride, _mm256_permute2f128_pd(t0, t2, 0x31));
      _mm256_storeu_pd(to + 3 * gt_stride, _mm256_permute2f128_pd(t1, t3, 0x31));
    }
    for (Eigen::Index k = blocked_m; k < m; ++k) {
      for (Eigen::Index i = j; i < j + 4; ++i) gt_data[i + k * gt_stride] = g_data[k + i * m];
    }
  }
  for (Eigen::Index k = 0; k < m; ++k) {
    for (Eigen::Index i = blocked_n; i < n; ++i) gt_data[i + k * gt_stride] = g_data[k + i * m];
  }
}

__attribute__((target("avx2"))) void NormalTilesAvx2(const Eigen::MatrixXd& gt, Eigen::Index n,
                                                     Eigen::MatrixXd& h) {
  NormalTiles<Quad>(gt, n, h);
}

void NormalTilesSse2(const Eigen::MatrixXd& gt, Eigen::Index n, Eigen::MatrixXd& h) {
  NormalTiles<Pair>(gt, n, h);
}

}  // namespace

Eigen::MatrixXd NormalMatrix(const Eigen::MatrixXd& g, common::SimdPath path) {
  const Eigen::Index n = g.cols();
  const Eigen::Index padded = (n + kRowPadding - 1) / kRowPadding * kRowPadding;
  Eigen::MatrixXd gt(padded, g.rows());
  // The padding rows by plain stores (Eigen's setZero of these few rows calls memset per column).
  for (Eigen::Index k = 0; k < gt.cols(); ++k) {
    for (Eigen::Index i = n; i < padded; ++i) gt(i, k) = 0.0;
  }
  Eigen::MatrixXd h(n, n);
  if (path == common::SimdPath::kAvx2) {
    TransposeAvx2(g, gt);
    NormalTilesAvx2(gt, n, h);
  } else {
    gt.topRows(n) = g.transpose();
    NormalTilesSse2(gt, n, h);
  }
  return h;
}

Eigen::MatrixXd NormalMatrix(const Eigen::MatrixXd& g) {
  return NormalMatrix(g, common::FastestSimdPath());
}

}  // namespace curesim::control
