// G' G from its lower triangle, against the dense product it replaced and the sums in order.
#include "curesim/control/normal_matrix.hpp"

#include <gtest/gtest.h>

#include <random>

namespace curesim::control {
namespace {

// Entries spread over many orders of magnitude, as the plan's exposures are, so that a change of
// the summation order shows in the last bits.
Eigen::MatrixXd SpreadMatrix(Eigen::Index rows, Eigen::Index cols, std::mt19937& rng) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Eigen::MatrixXd g(rows, cols);
  for (Eigen::Index i = 0; i < g.size(); ++i) {
    g.data()[i] = uniform(rng) * std::exp(-8.0 * uniform(rng));
  }
  return g;
}

TEST(NormalMatrix, EqualsTheDenseProductToRoundOff) {
  std::mt19937 rng(7);
  for (const Eigen::Index rows : {3, 9, 17, 100, 101, 600}) {
    for (Eigen::Index cols = 1; cols <= 57; ++cols) {
      const Eigen::MatrixXd g = SpreadMatrix(rows, cols, rng);
      const Eigen::MatrixXd dense = g.transpose() * g;
      const Eigen::MatrixXd h = NormalMatrix(g);
      ASSERT_EQ(h.rows(), cols);
      ASSERT_EQ(h.cols(), cols);
      // Any summation order of non-negative terms is within m eps of the sum.
      EXPECT_LE((h - dense).cwiseAbs().maxCoeff(), 1e-13 * dense.cwiseAbs().maxCoeff())
          << rows << " x " << cols;
    }
  }
}

// Exactly, where the compiler does not fuse a * b + c into one rounding (-mfma), which it may do in
// one loop and not in another.
#if !defined(__FMA__)
TEST(NormalMatrix, IsSymmetricWithEachEntrySummedInOrder) {
  std::mt19937 rng(11);
  for (const Eigen::Index rows : {0, 1, 3, 8, 17, 101, 800}) {
    for (Eigen::Index cols = 0; cols <= 13; ++cols) {
      const Eigen::MatrixXd g = SpreadMatrix(rows, cols, rng);
      const Eigen::MatrixXd h = NormalMatrix(g);
      ASSERT_EQ(h.rows(), cols);
      EXPECT_TRUE((h.array() == h.transpose().array()).all()) << rows << " x " << cols;
      for (Eigen::Index i = 0; i < cols; ++i) {
        for (Eigen::Index j = 0; j <= i; ++j) {
          double sum = 0.0;
          for (Eigen::Index k = 0; k < rows; ++k) sum += g(k, i) * g(k, j);
          EXPECT_EQ(h(i, j), sum) << rows << " x " << cols << ", entry " << i << ", " << j;
        }
      }
    }
  }
}
#endif

TEST(NormalMatrix, KernelsAgreeExactly) {
  if (!common::HasAvx2()) GTEST_SKIP() << "no AVX2 on this processor";
  std::mt19937 rng(13);
  for (const Eigen::Index rows : {0, 1, 5, 100, 257}) {
    for (Eigen::Index cols = 0; cols <= 57; ++cols) {
      const Eigen::MatrixXd g = SpreadMatrix(rows, cols, rng);
      EXPECT_TRUE((NormalMatrix(g, common::SimdPath::kAvx2).array() ==
                   NormalMatrix(g, common::SimdPath::kSse2).array())
                      .all())
          << rows << " x " << cols;
    }
  }
}

}  // namespace
}  // namespace curesim::control
