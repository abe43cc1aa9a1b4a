// G' G from its lower triangle, against the dense product it replaced.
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

// The claim of the header, on the build it is made for: bit for bit the dense product, so that the
// plan is unchanged (Eigen's kernels differ with AVX or FMA, and so would the dense product).
#if defined(__SSE2__) && !defined(__AVX__) && !defined(__FMA__)
TEST(NormalMatrix, IsTheDenseProductBitForBitOnTheDefaultBuild) {
  std::mt19937 rng(11);
  for (const Eigen::Index rows : {3, 8, 9, 15, 16, 17, 80, 99, 100, 101, 107, 300, 500, 800}) {
    for (Eigen::Index cols = 1; cols <= 57; ++cols) {
      const Eigen::MatrixXd g = SpreadMatrix(rows, cols, rng);
      const Eigen::MatrixXd dense = g.transpose() * g;
      EXPECT_TRUE((NormalMatrix(g).array() == dense.array()).all()) << rows << " x " << cols;
    }
  }
}
#endif

}  // namespace
}  // namespace curesim::control
