// The plan's AVX2 kernels against their SSE2 paths: the same numbers, bit for bit (no FMA).
#include "curesim/control/plan_kernels.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "curesim/control/scan_plan.hpp"
#include "curesim/plant/small_argument_exp.hpp"

namespace curesim::control {
namespace {

// A column's cells and their bleaching state, with BleachedColumn's scratch.
struct Cells {
  explicit Cells(Eigen::Index m)
      : beta(m, 1.0),
        half_before(m, 0.0),
        dose(m, 0.0),
        column(m, 0.0),
        exp_argument(m),
        exp_chunk(m) {}
  BleachingState State() {
    return {beta.data(), half_before.data(), dose.data(), exp_argument.data(), exp_chunk.data()};
  }
  std::vector<double> beta, half_before, dose, column;
  std::vector<double> exp_argument;
  std::vector<Eigen::Index> exp_chunk;
};

// The header's formula of BleachedColumn cell by cell, as three plain loops.
void BleachedColumnByCell(Eigen::Index m, double a, bool first_variable, const double* d,
                          const double* shape, const double* root_eta, double* beta,
                          double* half_before, double* dose, double* column) {
  for (Eigen::Index r = 0; r < m; ++r) {
    const double half = 0.5 * d[r];
    const double exponent = a * (half_before[r] + half);
    beta[r] *= plant::ExpOfSmall(-exponent);
    half_before[r] = half;
    if (first_variable || exponent > kSmallBleachExponent) {
      beta[r] = std::exp(-a * (dose[r] + 0.5 * d[r]));
    }
    dose[r] += d[r];
    column[r] = root_eta[r] * shape[r] * beta[r];
  }
}

// Bleaching exponents a (half_before + d / 2) on both sides of kSmallBleachExponent, so that both
// the running product and the exp are taken, over sizes with and without a remainder of the
// vector width: either path as the formula cell by cell, bit for bit.
TEST(PlanKernels, BleachedColumnEqualsTheFormulaCellByCellOnEitherPath) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double a = 0.7;
  std::vector<common::SimdPath> paths = {common::SimdPath::kSse2};
  if (common::HasAvx2()) paths.push_back(common::SimdPath::kAvx2);
  for (const common::SimdPath path : paths) {
    for (const Eigen::Index m : {0, 1, 3, 4, 5, 8, 13, 100, 101}) {
      std::vector<double> shape(m), root_eta(m);
      for (Eigen::Index r = 0; r < m; ++r) {
        shape[r] = uniform(rng);
        root_eta[r] = std::sqrt(uniform(rng));
      }
      Cells fast(m), by_cell(m);
      for (int variable = 0; variable < 12; ++variable) {
        std::vector<double> d(m);
        for (Eigen::Index r = 0; r < m; ++r) {
          d[r] = 0.05 * uniform(rng) * std::exp(-6.0 * uniform(rng));
        }
        const bool first = variable == 0;
        BleachedColumn(path, m, a, first, d.data(), shape.data(), root_eta.data(), fast.State(),
                       fast.column.data());
        BleachedColumnByCell(m, a, first, d.data(), shape.data(), root_eta.data(),
                             by_cell.beta.data(), by_cell.half_before.data(), by_cell.dose.data(),
                             by_cell.column.data());
        EXPECT_EQ(fast.beta, by_cell.beta) << m << " cells, variable " << variable;
        EXPECT_EQ(fast.half_before, by_cell.half_before) << m << " cells, variable " << variable;
        EXPECT_EQ(fast.dose, by_cell.dose) << m << " cells, variable " << variable;
        EXPECT_EQ(fast.column, by_cell.column) << m << " cells, variable " << variable;
      }
    }
  }
}

// Segments' columns formed in the kernel, all in one call, are, bit for bit on either path, the
// header's formula cell by cell, variable after variable, for the dose and shape of the Eigen
// expressions ScanPlanner::Exposures took before.
TEST(PlanKernels, BleachedSegmentColumnsEqualTheFormulaCellByCell) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double a = 0.7;
  constexpr int kSegments = 12;
  std::vector<common::SimdPath> paths = {common::SimdPath::kSse2};
  if (common::HasAvx2()) paths.push_back(common::SimdPath::kAvx2);
  for (const common::SimdPath path : paths) {
    for (const Eigen::Index m : {0, 1, 3, 4, 5, 8, 13, 100, 101}) {
      Eigen::ArrayXd eta(m), root_eta(m);
      for (Eigen::Index r = 0; r < m; ++r) {
        eta(r) = uniform(rng);
        root_eta(r) = std::sqrt(eta(r));
      }
      // The tables at the segments' nodes, rising from node to node.
      Eigen::ArrayXXd square(m, kSegments + 1), atan(m, kSegments + 1);
      square.col(0) = 0.01 * Eigen::ArrayXd::Random(m);
      atan.col(0) = 0.05 * Eigen::ArrayXd::Random(m);
      for (int s = 0; s < kSegments; ++s) {
        square.col(s + 1) = square.col(s) + 0.04 * uniform(rng);
        atan.col(s + 1) = atan.col(s) + 0.05 * uniform(rng);
      }
      const Eigen::ArrayXXd square_increment =
          square.rightCols(kSegments) - square.leftCols(kSegments);
      const Eigen::ArrayXXd atan_increment = atan.rightCols(kSegments) - atan.leftCols(kSegments);
      std::vector<SegmentTables> segments;
      for (int s = 0; s < kSegments; ++s) {
        const double rho = s == 3 ? 0.0 : 20.0 * uniform(rng);
        segments.push_back({eta.data(), std::min(1.0, 0.2 * rho), rho,
                            square_increment.col(s).data(), atan_increment.col(s).data()});
      }
      Cells fused(m), given(m);
      Eigen::MatrixXd fused_columns(m, kSegments);
      BleachedSegmentColumns(path, m, a, true, SegmentList{segments.data(), kSegments, m},
                             root_eta.data(), fused.State(), fused_columns.data());
      for (int s = 0; s < kSegments; ++s) {
        const SegmentTables& t = segments[static_cast<std::size_t>(s)];
        const Eigen::ArrayXd d = eta * t.u * t.rho * (square.col(s + 1) - square.col(s));
        const Eigen::ArrayXd shape = atan.col(s + 1) - atan.col(s);
        BleachedColumnByCell(m, a, s == 0, d.data(), shape.data(), root_eta.data(),
                             given.beta.data(), given.half_before.data(), given.dose.data(),
                             given.column.data());
        for (Eigen::Index r = 0; r < m; ++r) {
          EXPECT_EQ(fused_columns(r, s), given.column[static_cast<std::size_t>(r)])
              << m << " cells, segment " << s;
        }
      }
      EXPECT_EQ(fused.beta, given.beta) << m << " cells";
      EXPECT_EQ(fused.half_before, given.half_before) << m << " cells";
      EXPECT_EQ(fused.dose, given.dose) << m << " cells";
    }
  }
}

// Every column c of a factor of k_all rows, as SolveNonNegativeQp's warm start forms it, on either
// path against the formula row by row, t ascending, then the division: bit for bit, and only
// column c below its diagonal changes (besides the rows past k_all).
TEST(PlanKernels, FactorColumnEqualsTheFormulaRowByRow) {
  std::mt19937 rng(19);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<common::SimdPath> paths = {common::SimdPath::kSse2};
  if (common::HasAvx2()) paths.push_back(common::SimdPath::kAvx2);
  for (const common::SimdPath path : paths) {
    for (const Eigen::Index k_all : {1, 2, 3, 5, 8, 9, 17, 53}) {
      Eigen::MatrixXd l = Eigen::MatrixXd::Zero(k_all + kFactorColumnOverrun, k_all);
      for (Eigen::Index c = 0; c < k_all; ++c) {
        for (Eigen::Index k = 0; k < k_all; ++k) {
          l(k, c) = uniform(rng) * std::exp(-4.0 * std::abs(uniform(rng)));
        }
        l(c, c) = 0.5 + std::abs(uniform(rng));
      }
      for (Eigen::Index c = 0; c < k_all; ++c) {
        Eigen::MatrixXd by_row = l, fast = l;
        for (Eigen::Index k = c + 1; k < k_all; ++k) {
          double entry = by_row(k, c);
          for (Eigen::Index t = 0; t < c; ++t) entry -= by_row(k, t) * by_row(c, t);
          by_row(k, c) = entry / by_row(c, c);
        }
        FactorColumn(path, fast, c, k_all);
        EXPECT_TRUE((fast.topRows(k_all).array() == by_row.topRows(k_all).array()).all())
            << k_all << " rows, column " << c;
      }
    }
  }
}

}  // namespace
}  // namespace curesim::control
