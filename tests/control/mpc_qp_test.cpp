// The MPC QP (paper Eqs. 27-31) built from the condensed prediction: cost, constraints, and the
// unconstrained closed form, at the model defaults.

#include "curesim/control/mpc_qp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "curesim/control/qp_solver.hpp"
#include "support/qp_reference.hpp"

namespace curesim::control {
namespace {

constexpr double kDistance = 0.05;
constexpr double kPhotonEnergy = 327744.0;
const double kKappa = -0.186 * std::sqrt(0.6 * 10.0 * 85.0);
constexpr double kControlPeriod = 0.05;
constexpr int kHp = 8;
constexpr int kHu = 6;
const double kAmplitudeMax = AmplitudeFromPower(300.0, kDistance, kPhotonEnergy);

struct MpcCase {
  ReducedCureModel model;
  Eigen::VectorXd monomer;
  Eigen::VectorXd gain;
  SourceInput previous;
  CondensedPrediction prediction;
  MpcQpSpec spec;
};

// Source mid-panel at 60 % amplitude, cells behind it half cured, a set point of m = 0.5 and Q on
// the footprint only.
MpcCase DefaultCase(const SourceInput& previous = SourceInput(0.6 * kAmplitudeMax, 0.7)) {
  Eigen::VectorXd x(140);
  for (Eigen::Index j = 0; j < x.size(); ++j) x(j) = (static_cast<double>(j) + 0.5) * 0.01;
  ReducedCureModel model(TriangularSource(x, AreaMatchedHalfWidth(kDistance)), kKappa,
                         kControlPeriod);
  Eigen::VectorXd monomer(140);
  for (Eigen::Index j = 0; j < 140; ++j) {
    monomer(j) = 0.75 + 0.25 * std::tanh((x(j) - previous(kPosition)) / 0.05);
  }
  const Eigen::VectorXd gain = Eigen::VectorXd::Ones(140);
  const LinearCureModel linear = model.Linearise(monomer, gain, previous);
  CondensedPrediction prediction = Condense(linear, monomer, previous, kHp, kHu);
  const auto footprint = static_cast<Eigen::Index>(prediction.rows.size());
  MpcQpSpec spec;
  spec.reference = Eigen::MatrixXd::Constant(footprint, kHp, 0.5);
  spec.state_weight = Eigen::MatrixXd::Ones(footprint, kHp);
  spec.increment_weight = Eigen::Vector2d(1e-2, 1.0);
  spec.input_lower = SourceInput(0.0, 0.2);
  spec.input_upper = SourceInput(kAmplitudeMax, 1.2);
  spec.increment_lower = SourceInput(-0.2 * kAmplitudeMax, 0.0);
  spec.increment_upper = SourceInput(0.2 * kAmplitudeMax, 0.2 * kControlPeriod);
  return MpcCase{std::move(model), monomer, gain, previous, std::move(prediction), spec};
}

// A footprint matrix of the spec (|F| x H_p) on every cell, `elsewhere` off the footprint.
Eigen::MatrixXd OnEveryCell(const CondensedPrediction& prediction, const Eigen::MatrixXd& on_f,
                            double elsewhere) {
  Eigen::MatrixXd every = Eigen::MatrixXd::Constant(prediction.num_cells(), on_f.cols(), elsewhere);
  for (std::size_t r = 0; r < prediction.rows.size(); ++r) {
    every.row(prediction.rows[r]) = on_f.row(static_cast<Eigen::Index>(r));
  }
  return every;
}

Eigen::VectorXd RandomIncrements(testing::TestRandom& random, double du, double dx_lo,
                                 double dx_hi) {
  Eigen::VectorXd z(2 * kHu);
  for (int l = 0; l < kHu; ++l) {
    z(2 * l) = random.Uniform(-du, du);
    z(2 * l + 1) = random.Uniform(dx_lo, dx_hi);
  }
  return z;
}

TEST(MpcQp, CostIsTheHorizonCostOfThePrediction) {
  const MpcCase s = DefaultCase();
  const QpProblem qp = BuildMpcQp(s.prediction, s.spec);
  testing::TestRandom random(1);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd z = RandomIncrements(random, 0.07, 0.0, 0.01);
    const Eigen::MatrixXd error =
        s.prediction.Predict(z) - OnEveryCell(s.prediction, s.spec.reference, 0.5);
    const Eigen::MatrixXd weight = OnEveryCell(s.prediction, s.spec.state_weight, 0.0);
    double v = 0.0;
    for (int i = 0; i < kHp; ++i) {
      v += error.col(i).dot(weight.col(i).cwiseProduct(error.col(i)));
    }
    for (int l = 0; l < kHu; ++l) {
      v += s.spec.increment_weight.dot(z.segment<2>(2 * l).cwiseAbs2());
    }
    EXPECT_NEAR(qp.Cost(z), v, 1e-12 * v);
  }
}

TEST(MpcQp, HessianAndGradientAreTheDenseFormulaOfEq29) {
  MpcCase s = DefaultCase();
  // Weights that vary with the cell and the step, and vanish on part of the footprint, as the
  // plan-following controller's do (BuildMpcQp sums only where they enter).
  testing::TestRandom random(2);
  int vanishing = 0;
  for (Eigen::Index r = 0; r < s.spec.state_weight.rows(); ++r) {
    for (int i = 0; i < kHp; ++i) {
      const bool zero = random.Uniform(0.0, 1.0) < 0.3;
      s.spec.state_weight(r, i) = zero ? 0.0 : random.Uniform(0.1, 2.0);
      vanishing += zero ? 1 : 0;
    }
  }
  ASSERT_GT(vanishing, 0);
  const QpProblem qp = BuildMpcQp(s.prediction, s.spec);
  const Eigen::MatrixXd xi = s.prediction.DenseSensitivity();
  const Eigen::VectorXd q = OnEveryCell(s.prediction, s.spec.state_weight, 0.0).reshaped();
  const Eigen::VectorXd e =
      (s.prediction.free_response - OnEveryCell(s.prediction, s.spec.reference, 0.5)).reshaped();
  Eigen::VectorXd r(2 * kHu);
  for (int l = 0; l < kHu; ++l) r.segment<2>(2 * l) = s.spec.increment_weight;
  const Eigen::MatrixXd h =
      2.0 * (xi.transpose() * q.asDiagonal() * xi + Eigen::MatrixXd(r.asDiagonal()));
  const Eigen::VectorXd g = 2.0 * xi.transpose() * q.asDiagonal() * e;
  EXPECT_LE((qp.hessian - h).lpNorm<Eigen::Infinity>(), 1e-13 * h.lpNorm<Eigen::Infinity>());
  EXPECT_LE((qp.gradient - g).lpNorm<Eigen::Infinity>(), 1e-13 * g.lpNorm<Eigen::Infinity>());
  EXPECT_NEAR(qp.constant, e.dot(q.asDiagonal() * e), 1e-12 * qp.constant);
  EXPECT_EQ(qp.hessian, qp.hessian.transpose());
}

// c, summed from the footprint, is the sum over every cell that BuildMpcQp formed when its spec
// covered every cell, bit for bit: the weights zero off the footprint, the reference there either
// the free response (the tracking formulation's) or a set point (the paper's).
TEST(MpcQp, ConstantIsTheSumOverEveryCellExactly) {
  MpcCase s = DefaultCase();
  testing::TestRandom random(3);
  for (Eigen::Index r = 0; r < s.spec.state_weight.rows(); ++r) {
    for (int i = 0; i < kHp; ++i) {
      s.spec.state_weight(r, i) = random.Uniform(0.0, 1.0) < 0.2 ? 0.0 : random.Uniform(0.1, 2.0);
      s.spec.reference(r, i) = random.Uniform(0.3, 1.0);
    }
  }
  const double constant = BuildMpcQp(s.prediction, s.spec).constant;
  const Eigen::MatrixXd weight = OnEveryCell(s.prediction, s.spec.state_weight, 0.0);
  for (const bool set_point : {false, true}) {
    Eigen::MatrixXd reference = OnEveryCell(s.prediction, s.spec.reference, 0.5);
    if (!set_point) {
      reference = s.prediction.free_response;
      for (std::size_t r = 0; r < s.prediction.rows.size(); ++r) {
        reference.row(s.prediction.rows[r]) = s.spec.reference.row(static_cast<Eigen::Index>(r));
      }
    }
    double dense = 0.0;
    for (int i = 0; i < kHp; ++i) {
      dense +=
          weight.col(i).dot((s.prediction.free_response.col(i) - reference.col(i)).cwiseAbs2());
    }
    EXPECT_EQ(constant, dense) << "set point " << set_point;
  }
}

TEST(MpcQp, UnconstrainedMpcEqualsTheClosedForm) {
  MpcCase s = DefaultCase();
  const double inf = std::numeric_limits<double>::infinity();
  s.spec.input_lower = SourceInput(-inf, -inf);
  s.spec.input_upper = SourceInput(inf, inf);
  s.spec.increment_lower = SourceInput(-inf, -inf);
  s.spec.increment_upper = SourceInput(inf, inf);
  const QpProblem qp = BuildMpcQp(s.prediction, s.spec);
  EXPECT_EQ(qp.num_inequalities(), 0);
  const Eigen::VectorXd exact = -qp.hessian.llt().solve(qp.gradient);
  for (const bool polish : {false, true}) {
    QpSolverOptions options;
    options.polish = polish;
    const QpSolution solution = SolveQp(qp, Eigen::VectorXd::Zero(2 * kHu), options);
    EXPECT_TRUE(solution.converged) << ToString(solution.status);
    EXPECT_LE((solution.z - exact).lpNorm<Eigen::Infinity>(),
              1e-6 * std::max(1.0, exact.lpNorm<Eigen::Infinity>()))
        << "polish " << polish;
  }
}

TEST(MpcQp, ConstraintsEncodeTheInputAndIncrementBounds) {
  const MpcCase s = DefaultCase(SourceInput(0.5 * kAmplitudeMax, 1.17));  // 3 cm from x_hi
  const QpProblem qp = BuildMpcQp(s.prediction, s.spec);
  testing::TestRandom random(2);
  int feasible = 0;
  for (int trial = 0; trial < 400; ++trial) {
    // Alternately moves inside the increment box (only the cumulative x_hi limit can bite) and
    // moves that may leave any bound.
    const Eigen::VectorXd z = trial % 2 == 0 ? RandomIncrements(random, 0.02, 0.0, 0.007)
                                             : RandomIncrements(random, 0.12, -0.002, 0.012);
    const Eigen::VectorXd inputs = InputSequence(s.previous, z);
    bool direct = true;
    for (int l = 0; l < kHu; ++l) {
      const SourceInput u = inputs.segment<2>(2 * l);
      const SourceInput du = z.segment<2>(2 * l);
      direct = direct && (u.array() >= s.spec.input_lower.array()).all() &&
               (u.array() <= s.spec.input_upper.array()).all() &&
               (du.array() >= s.spec.increment_lower.array()).all() &&
               (du.array() <= s.spec.increment_upper.array()).all();
    }
    EXPECT_EQ(qp.MaxViolation(z) <= 0.0, direct) << "trial " << trial;
    feasible += direct ? 1 : 0;
  }
  EXPECT_GT(feasible, 5);  // both outcomes are exercised
  EXPECT_LT(feasible, 395);
  // Input bounds from i = 1 on are rows (the first step's are in the box): at most 4 per step.
  EXPECT_LE(qp.num_inequalities(), 4 * (kHu - 1));
}

TEST(MpcQp, RowsThatTheBoxImpliesAreLeftOut) {
  // Mid-panel: dx_a >= 0 implies x_a >= x_lo, and x_hi is 6 steps of 1 cm away at least 0.5 m.
  const MpcCase mid = DefaultCase(SourceInput(0.5 * kAmplitudeMax, 0.7));
  const QpProblem qp = BuildMpcQp(mid.prediction, mid.spec);
  for (Eigen::Index r = 0; r < qp.num_inequalities(); ++r) {
    for (int l = 0; l < kHu; ++l) EXPECT_EQ(qp.inequality_matrix(r, 2 * l + 1), 0.0);
  }
  // From u_m = u_max / 2, slews of 0.2 u_max can pass either limit from the third step: i = 2 .. 5.
  EXPECT_EQ(qp.num_inequalities(), 2 * 4);
  // Near the end of the scan the x_hi rows come back (x_hi - x_a = 1.5 cm: from i = 1 on).
  const MpcCase end = DefaultCase(SourceInput(0.5 * kAmplitudeMax, 1.185));
  EXPECT_EQ(BuildMpcQp(end.prediction, end.spec).num_inequalities(), 2 * 4 + (kHu - 1));
}

TEST(MpcQp, PreviousInputJustOutsideItsBoundsKeepsTheQpFeasible) {
  // Round-off at the end of the scan: x_a a hair beyond x_hi while the source may not reverse.
  const MpcCase s = DefaultCase(SourceInput(0.5 * kAmplitudeMax, 1.2 + 1e-15));
  const QpProblem qp = BuildMpcQp(s.prediction, s.spec);
  EXPECT_LE(qp.MaxViolation(Eigen::VectorXd::Zero(2 * kHu)), 0.0);
  const QpSolution solution = SolveQp(qp, Eigen::VectorXd::Zero(2 * kHu));
  EXPECT_TRUE(solution.converged) << ToString(solution.status);
  const Eigen::VectorXd inputs = InputSequence(s.previous, solution.z);
  for (int l = 0; l < kHu; ++l) EXPECT_LE(inputs(2 * l + 1), s.previous(kPosition) + 1e-9);
}

TEST(MpcQp, DefaultStepSolvesWithinAllBounds) {
  const MpcCase s = DefaultCase();
  const QpProblem qp = BuildMpcQp(s.prediction, s.spec);
  const QpSolution solution = SolveQp(qp, Eigen::VectorXd::Zero(2 * kHu));
  ASSERT_TRUE(solution.converged) << ToString(solution.status);
  EXPECT_LE(solution.max_violation, 1e-9);
  EXPECT_LT(solution.cost, qp.Cost(Eigen::VectorXd::Zero(2 * kHu)));
  // KKT at the solution (44 constraints are too many to enumerate active sets here).
  const testing::KktReport kkt = testing::CheckKkt(qp, solution.z, 1e-7);
  EXPECT_LE(kkt.stationarity, 1e-9 * (1.0 + qp.gradient.lpNorm<Eigen::Infinity>()));
  EXPECT_LE(kkt.primal_violation, 1e-9);
  EXPECT_LE(kkt.complementarity, 1e-9);
  // SLSQP alone agrees with the polished solution.
  QpSolverOptions slsqp_only;
  slsqp_only.polish = false;
  const QpSolution slsqp = SolveQp(qp, Eigen::VectorXd::Zero(2 * kHu), slsqp_only);
  EXPECT_TRUE(slsqp.converged) << ToString(slsqp.status);
  EXPECT_LE((slsqp.z - solution.z).lpNorm<Eigen::Infinity>(), 1e-6);
}

TEST(MpcQp, InputSequenceHelpersAgree) {
  testing::TestRandom random(3);
  const Eigen::VectorXd z = RandomIncrements(random, 0.07, 0.0, 0.01);
  const SourceInput previous(0.2, 0.5);
  Eigen::VectorXd repeated(2 * kHu);
  for (int l = 0; l < kHu; ++l) repeated.segment<2>(2 * l) = previous;
  EXPECT_LE((InputSequence(previous, z) - (repeated + IncrementSummation(kHu) * z))
                .lpNorm<Eigen::Infinity>(),
            1e-15);
  const Eigen::VectorXd shifted = ShiftIncrements(z);
  EXPECT_EQ(shifted.head(2 * kHu - 2), z.tail(2 * kHu - 2));
  EXPECT_EQ(shifted.tail(2).norm(), 0.0);
  EXPECT_THROW(ShiftIncrements(Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

TEST(MpcQp, RejectsMisshapenSpecsAndNegativeWeights) {
  MpcCase s = DefaultCase();
  MpcQpSpec bad = s.spec;
  bad.reference = Eigen::MatrixXd::Zero(s.spec.reference.rows(), kHp - 1);
  EXPECT_THROW(BuildMpcQp(s.prediction, bad), std::invalid_argument);
  bad = s.spec;
  bad.increment_weight(1) = -1.0;
  EXPECT_THROW(BuildMpcQp(s.prediction, bad), std::invalid_argument);
}

// BuildMpcQp on the AVX2 and on the SSE2 path: the same H, g and c exactly, with weights that vary
// with the cell and the step.
TEST(MpcQp, BuildPathsAgreeExactly) {
  if (!common::HasAvx2()) GTEST_SKIP() << "no AVX2";
  MpcCase s = DefaultCase();
  testing::TestRandom random(29);
  for (Eigen::Index r = 0; r < s.spec.state_weight.rows(); ++r) {
    for (int i = 0; i < kHp; ++i) {
      s.spec.state_weight(r, i) = random.Uniform(0.0, 1.0) < 0.3 ? 0.0 : random.Uniform(0.1, 2.0);
      s.spec.reference(r, i) = random.Uniform(0.3, 0.9);
    }
  }
  const QpProblem sse2 = BuildMpcQp(common::SimdPath::kSse2, s.prediction, s.spec);
  const QpProblem avx2 = BuildMpcQp(common::SimdPath::kAvx2, s.prediction, s.spec);
  EXPECT_TRUE((avx2.hessian.array() == sse2.hessian.array()).all());
  EXPECT_TRUE((avx2.gradient.array() == sse2.gradient.array()).all());
  EXPECT_EQ(avx2.constant, sse2.constant);
}

// The AVX2 and SSE2 paths of H's sums on the footprint, exactly, and both the sums in order.
TEST(MpcQp, CostCouplingPathsAgreeExactly) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> uniform(0.0, 2.0);
  for (const Eigen::Index f : {1, 3, 4, 7, 24, 33}) {
    const int hp = 8;
    Eigen::ArrayXXd weighted(f, hp);
    Eigen::MatrixXd sums(f, hp);
    for (Eigen::Index i = 0; i < weighted.size(); ++i) {
      weighted.data()[i] = uniform(rng) * std::exp(-6.0 * uniform(rng));
      sums.data()[i] = uniform(rng) * std::exp(-6.0 * uniform(rng));
    }
    for (int l = 0; l < 6; ++l) {
      for (int lp = 0; lp <= l; ++lp) {
        Eigen::ArrayXd sse2(f);
        CostCoupling(common::SimdPath::kSse2, l, lp, weighted, sums, sse2);
        for (Eigen::Index r = 0; r < f; ++r) {
          double sum = weighted(r, l) * sums(r, l - lp);
          for (int i = l + 1; i < hp; ++i) sum += weighted(r, i) * sums(r, i - lp);
          EXPECT_EQ(sse2(r), sum) << f << " cells, l " << l << ", l' " << lp << ", cell " << r;
        }
        if (!common::HasAvx2()) continue;
        Eigen::ArrayXd avx2(f);
        CostCoupling(common::SimdPath::kAvx2, l, lp, weighted, sums, avx2);
        EXPECT_TRUE((avx2 == sse2).all()) << f << " cells, l " << l << ", l' " << lp;
      }
    }
  }
}

}  // namespace
}  // namespace curesim::control
