// The condensed prediction (paper Eqs. 21-26) against a brute-force dense construction, against
// stepping the linear model, and against the nonlinear reduced model it linearises.

#include "curesim/control/condensed_prediction.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "curesim/control/mpc_qp.hpp"
#include "support/qp_reference.hpp"

namespace curesim::control {
namespace {

constexpr double kDistance = 0.05;
const double kKappa = -0.186 * std::sqrt(0.6 * 10.0 * 85.0);
constexpr double kControlPeriod = 0.05;
constexpr int kPredictionHorizon = 8;
constexpr int kControlHorizon = 6;

ReducedCureModel DefaultModel() {
  Eigen::VectorXd x(140);
  for (Eigen::Index j = 0; j < x.size(); ++j) x(j) = (static_cast<double>(j) + 0.5) * 0.01;
  return ReducedCureModel(TriangularSource(x, AreaMatchedHalfWidth(kDistance)), kKappa,
                          kControlPeriod);
}

struct Case {
  Eigen::VectorXd monomer;  // m(k), also the linearisation state m0
  Eigen::VectorXd gain;
  SourceInput input_point;     // U0
  SourceInput previous_input;  // U(k-1)
  Eigen::VectorXd z;
};

Case RandomCase(testing::TestRandom& random, bool same_point) {
  Case c;
  c.monomer = random.Uniform(140, 0.4, 1.0);
  c.gain = random.Uniform(140, 0.6, 1.2);
  c.previous_input = SourceInput(random.Uniform(0.05, 0.34), random.Uniform(0.3, 1.1));
  c.input_point = same_point ? c.previous_input
                             : SourceInput(random.Uniform(0.07, 0.34),
                                           c.previous_input(kPosition) + random.Uniform(0.0, 0.02));
  c.z.resize(2 * kControlHorizon);
  for (int l = 0; l < kControlHorizon; ++l) {
    c.z(2 * l) = random.Uniform(-0.07, 0.07);
    c.z(2 * l + 1) = random.Uniform(0.0, 0.01);
  }
  return c;
}

struct DensePrediction {
  Eigen::MatrixXd gamma;   // N Hp x N
  Eigen::VectorXd offset;  // N Hp
  Eigen::MatrixXd xi;      // N Hp x 2 Hu
};

// Eqs. 24-26 taken literally, with dense N x N powers of A (plus the affine term for U0 != U(k-1)).
DensePrediction BruteForce(const LinearCureModel& linear, const SourceInput& previous, int hp,
                           int hu) {
  const Eigen::Index n = linear.a.size();
  const Eigen::MatrixXd a = linear.a.asDiagonal();
  std::vector<Eigen::MatrixXd> power(static_cast<std::size_t>(hp + 1));
  power[0] = Eigen::MatrixXd::Identity(n, n);
  for (int p = 1; p <= hp; ++p) power[p] = a * power[p - 1];
  const Eigen::VectorXd b_d = linear.b * (previous - linear.input_point);
  DensePrediction d;
  d.gamma = Eigen::MatrixXd::Zero(n * hp, n);
  d.offset = Eigen::VectorXd::Zero(n * hp);
  d.xi = Eigen::MatrixXd::Zero(n * hp, 2 * hu);
  for (int i = 0; i < hp; ++i) {
    d.gamma.middleRows(i * n, n) = power[i + 1];
    for (int s = 0; s <= i; ++s) d.offset.segment(i * n, n) += power[i - s] * b_d;
    for (int l = 0; l <= i && l < hu; ++l) {
      Eigen::MatrixXd block = Eigen::MatrixXd::Zero(n, 2);
      for (int s = l; s <= i; ++s) block += power[i - s] * linear.b;
      d.xi.block(i * n, 2 * l, n, 2) = block;
    }
  }
  return d;
}

TEST(CondensedPrediction, MatchesABruteForceDenseConstruction) {
  const ReducedCureModel model = DefaultModel();
  testing::TestRandom random(11);
  for (int trial = 0; trial < 4; ++trial) {
    SCOPED_TRACE(::testing::Message() << "trial " << trial);
    const Case c = RandomCase(random, trial % 2 == 0);
    const LinearCureModel linear = model.Linearise(c.monomer, c.gain, c.input_point);
    const CondensedPrediction p =
        Condense(linear, c.monomer, c.previous_input, kPredictionHorizon, kControlHorizon);
    const DensePrediction d =
        BruteForce(linear, c.previous_input, kPredictionHorizon, kControlHorizon);
    const Eigen::VectorXd free = d.gamma * c.monomer + d.offset;
    EXPECT_LE((free - p.free_response.reshaped()).lpNorm<Eigen::Infinity>(), 1e-13);
    const Eigen::MatrixXd xi = p.DenseSensitivity();
    EXPECT_LE((xi - d.xi).lpNorm<Eigen::Infinity>(), 1e-13 * d.xi.lpNorm<Eigen::Infinity>());
    // Eq. 24 as a whole.
    EXPECT_LE((p.Predict(c.z).reshaped() - (free + d.xi * c.z)).lpNorm<Eigen::Infinity>(), 1e-13);
  }
}

TEST(CondensedPrediction, MatchesSteppingTheLinearModel) {
  const ReducedCureModel model = DefaultModel();
  testing::TestRandom random(12);
  for (int trial = 0; trial < 6; ++trial) {
    SCOPED_TRACE(::testing::Message() << "trial " << trial);
    const Case c = RandomCase(random, trial % 2 == 1);
    const LinearCureModel linear = model.Linearise(c.monomer, c.gain, c.input_point);
    const CondensedPrediction p =
        Condense(linear, c.monomer, c.previous_input, kPredictionHorizon, kControlHorizon);
    const Eigen::MatrixXd predicted = p.Predict(c.z);
    const Eigen::VectorXd inputs = InputSequence(c.previous_input, c.z);
    Eigen::VectorXd m = c.monomer;
    for (int i = 0; i < kPredictionHorizon; ++i) {
      const SourceInput u = inputs.segment<2>(2 * std::min(i, kControlHorizon - 1));
      m = linear.a.cwiseProduct(m) + linear.b * (u - linear.input_point);
      EXPECT_LE((predicted.col(i) - m).lpNorm<Eigen::Infinity>(), 1e-14) << "step " << i;
    }
  }
}

TEST(CondensedPrediction, IsThePapersFormWhenLinearisedAtThePreviousInput) {
  const ReducedCureModel model = DefaultModel();
  testing::TestRandom random(13);
  const Case c = RandomCase(random, true);
  const LinearCureModel linear = model.Linearise(c.monomer, c.gain, c.input_point);
  const CondensedPrediction p = Condense(linear, c.monomer, c.previous_input, 8, 6);
  // No affine term: M_pred = gamma m(k) + xi z.
  Eigen::VectorXd power = linear.a;  // the diagonal of A^(i+1)
  for (int i = 0; i < 8; ++i) {
    EXPECT_LE((p.free_response.col(i) - power.cwiseProduct(c.monomer)).lpNorm<Eigen::Infinity>(),
              1e-15)
        << "step " << i;
    power = power.cwiseProduct(linear.a);
  }
  // xi's first column of blocks: B, (A + I) B, ... (Eq. 26).
  const Eigen::MatrixXd xi = p.DenseSensitivity();
  const Eigen::MatrixXd a_plus_i_b = (linear.a.array() + 1.0).matrix().asDiagonal() * linear.b;
  EXPECT_LE((xi.block(0, 0, 140, 2) - linear.b).lpNorm<Eigen::Infinity>(), 1e-16);
  EXPECT_LE((xi.block(140, 0, 140, 2) - a_plus_i_b).lpNorm<Eigen::Infinity>(), 1e-15);
  EXPECT_EQ(xi.block(0, 2, 140, 10).norm(), 0.0);  // causality
}

TEST(CondensedPrediction, StoresOnlyTheFootprintRows) {
  const ReducedCureModel model = DefaultModel();
  testing::TestRandom random(14);
  const Case c = RandomCase(random, false);
  const LinearCureModel linear = model.Linearise(c.monomer, c.gain, c.input_point);
  const CondensedPrediction p = Condense(linear, c.monomer, c.previous_input, 8, 6);
  EXPECT_EQ(p.rows, linear.footprint);
  for (int i = 0; i < 8; ++i) {
    const Eigen::MatrixXd block = p.Sensitivity(i);
    EXPECT_EQ(block.rows(), static_cast<Eigen::Index>(p.rows.size()));
    EXPECT_EQ(block.cols(), 12);
  }
  EXPECT_LE(p.rows.size(), 32u);
}

// BuildMpcQp forms H from the factors of the blocks: block (i, l) of xi is diag(S_(i-l+1)) B_F for
// l <= i, zero for l > i, exactly.
TEST(CondensedPrediction, TheBlocksAreTheProductsOfTheirFootprintFactors) {
  const ReducedCureModel model = DefaultModel();
  testing::TestRandom random(15);
  const Case c = RandomCase(random, false);
  const LinearCureModel linear = model.Linearise(c.monomer, c.gain, c.input_point);
  const CondensedPrediction p = Condense(linear, c.monomer, c.previous_input, 8, 6);
  const auto f = static_cast<Eigen::Index>(p.rows.size());
  ASSERT_EQ(p.footprint_b.rows(), f);
  ASSERT_EQ(p.footprint_b.cols(), 2);
  ASSERT_EQ(p.footprint_sums.rows(), f);
  ASSERT_EQ(p.footprint_sums.cols(), 8);
  for (Eigen::Index r = 0; r < f; ++r) {
    EXPECT_EQ(p.footprint_b.row(r), linear.b.row(p.rows[static_cast<std::size_t>(r)]));
  }
  for (int i = 0; i < 8; ++i) {
    for (int l = 0; l < 6; ++l) {
      const Eigen::MatrixXd expected =
          l <= i ? Eigen::MatrixXd(p.footprint_sums.col(i - l).asDiagonal() * p.footprint_b)
                 : Eigen::MatrixXd::Zero(f, 2);
      EXPECT_EQ(p.Sensitivity(i).middleCols(2 * l, 2), expected) << "block " << i << ", " << l;
    }
  }
}

// The free response on both paths: each column a o f_(i-1) + B d as the array expressions form it,
// exactly.
TEST(CondensedPrediction, FreeResponseIsTheRecursionExactlyOnBothPaths) {
  const ReducedCureModel model = DefaultModel();
  testing::TestRandom random(17);
  for (int trial = 0; trial < 4; ++trial) {
    const Case c = RandomCase(random, trial % 2 == 0);
    const LinearCureModel linear = model.Linearise(c.monomer, c.gain, c.input_point);
    const Eigen::VectorXd offset = linear.b * (c.previous_input - linear.input_point);
    Eigen::MatrixXd expected(c.monomer.size(), 8);
    expected.col(0) = linear.a.cwiseProduct(c.monomer) + offset;
    for (int i = 1; i < 8; ++i)
      expected.col(i) = linear.a.cwiseProduct(expected.col(i - 1)) + offset;
    for (const common::SimdPath path : {common::SimdPath::kSse2, common::SimdPath::kAvx2}) {
      if (path == common::SimdPath::kAvx2 && !common::HasAvx2()) continue;
      const CondensedPrediction p = Condense(path, linear, c.monomer, c.previous_input, 8, 6);
      EXPECT_TRUE((p.free_response.array() == expected.array()).all())
          << "trial " << trial << ", AVX2 " << (path == common::SimdPath::kAvx2);
    }
  }
}

// The product with a block, without forming it, is the product with the formed block exactly, on
// both paths.
TEST(CondensedPrediction, SensitivityTimesIsTheProductWithTheBlockExactly) {
  const ReducedCureModel model = DefaultModel();
  testing::TestRandom random(16);
  for (int trial = 0; trial < 4; ++trial) {
    const Case c = RandomCase(random, trial % 2 == 0);
    const LinearCureModel linear = model.Linearise(c.monomer, c.gain, c.input_point);
    const CondensedPrediction p = Condense(linear, c.monomer, c.previous_input, 8, 6);
    for (int i = 0; i < 8; ++i) {
      const Eigen::VectorXd formed = p.Sensitivity(i) * c.z;
      for (const common::SimdPath path : {common::SimdPath::kSse2, common::SimdPath::kAvx2}) {
        if (path == common::SimdPath::kAvx2 && !common::HasAvx2()) continue;
        Eigen::VectorXd product;
        p.SensitivityTimes(path, i, c.z, product);
        ASSERT_EQ(product.size(), formed.size());
        EXPECT_TRUE((product.array() == formed.array()).all())
            << "trial " << trial << ", block " << i << ", AVX2 "
            << (path == common::SimdPath::kAvx2);
      }
    }
  }
}

// Against the nonlinear reduced model it linearises (U0 = U(k-1), m0 = m(k)): exact for z = 0 over
// the whole horizon (the map is linear in m), and second-order in the moves at the first step,
// where halving the moves quarters the error. (Later steps keep B frozen at m0 as Eq. 14 does,
// which adds an error of order |dU| |m(k+i) - m0|.) The moves are small enough that no cell crosses
// a kink.
TEST(CondensedPrediction, AgreesWithTheReducedModelToFirstOrder) {
  const ReducedCureModel model = DefaultModel();
  testing::TestRandom random(15);
  const Eigen::VectorXd monomer = random.Uniform(140, 0.5, 1.0);
  const Eigen::VectorXd gain = random.Uniform(140, 0.6, 1.2);
  const SourceInput previous(0.2, 0.70);  // 2.08 mm from the nearest kink
  Eigen::VectorXd z(12);
  for (int l = 0; l < 6; ++l) {
    z(2 * l) = random.Uniform(-0.02, 0.02);
    z(2 * l + 1) = random.Uniform(-3e-4, 3e-4);
  }
  const LinearCureModel linear = model.Linearise(monomer, gain, previous);
  const CondensedPrediction p = Condense(linear, monomer, previous, 8, 6);

  const Eigen::MatrixXd free = p.Predict(Eigen::VectorXd::Zero(12));
  Eigen::VectorXd m = monomer;
  for (int i = 0; i < 8; ++i) {
    m = model.Step(m, gain, previous);
    EXPECT_LE((free.col(i) - m).lpNorm<Eigen::Infinity>(), 1e-15) << "step " << i;
  }

  std::vector<double> errors;
  for (const double scale : {1.0, 0.5, 0.25}) {
    const Eigen::VectorXd first = p.Predict(scale * z).col(0);
    const SourceInput input = previous + scale * z.head<2>();
    errors.push_back((first - model.Step(monomer, gain, input)).lpNorm<Eigen::Infinity>());
  }
  EXPECT_GT(errors[0], 0.0);
  EXPECT_NEAR(errors[0] / errors[1], 4.0, 0.05);
  EXPECT_NEAR(errors[1] / errors[2], 4.0, 0.05);
}

TEST(CondensedPrediction, RejectsInconsistentHorizonsAndSizes) {
  const ReducedCureModel model = DefaultModel();
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(140);
  const LinearCureModel linear = model.Linearise(ones, ones, SourceInput(0.2, 0.7));
  EXPECT_THROW(Condense(linear, ones, SourceInput(0.2, 0.7), 4, 6), std::invalid_argument);
  EXPECT_THROW(Condense(linear, ones, SourceInput(0.2, 0.7), 8, 0), std::invalid_argument);
  EXPECT_THROW(Condense(linear, Eigen::VectorXd::Ones(3), SourceInput(0.2, 0.7), 8, 6),
               std::invalid_argument);
  LinearCureModel truncated = linear;
  truncated.footprint.pop_back();
  EXPECT_THROW(Condense(truncated, ones, SourceInput(0.2, 0.7), 8, 6), std::invalid_argument);
  const CondensedPrediction p = Condense(linear, ones, SourceInput(0.2, 0.7), 8, 6);
  EXPECT_THROW(p.Predict(Eigen::VectorXd::Zero(5)), std::invalid_argument);
}

}  // namespace
}  // namespace curesim::control
