// SolveQp (the active set, NLopt SLSQP) against closed forms, the KKT conditions and an exact
// active-set enumeration (tests/support/qp_reference.hpp); outcomes of bad problems are data.

#include "curesim/control/qp_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>

#include "support/qp_reference.hpp"
// The solver's internal header (not a public one), for its product with the constraint rows.
#include "../../lib/control/src/qp_methods.hpp"

namespace curesim::control {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string Name(QpScaling scaling) {
  switch (scaling) {
    case QpScaling::kNone:
      return "None";
    case QpScaling::kDiagonal:
      return "Diagonal";
    case QpScaling::kCholesky:
      return "Cholesky";
  }
  return "?";
}

QpSolverOptions Options(QpScaling scaling, bool polish = true, bool active_set = true) {
  QpSolverOptions options;
  options.scaling = scaling;
  options.polish = polish;
  options.active_set = active_set;
  options.max_iterations = 1000;
  return options;
}

// How a problem is solved: SLSQP alone, SLSQP with polishing, or (the default) the active set
// first, SLSQP with polishing as its fallback.
enum class Method { kSlsqp, kPolishedSlsqp, kActiveSet };

std::string Name(Method method) {
  switch (method) {
    case Method::kSlsqp:
      return "Slsqp";
    case Method::kPolishedSlsqp:
      return "Polished";
    case Method::kActiveSet:
      return "ActiveSet";
  }
  return "?";
}

// Every scaling and method: without polishing the tests check SLSQP's own solution.
class QpSolverVariants : public ::testing::TestWithParam<std::tuple<QpScaling, Method>> {
 protected:
  QpSolverOptions VariantOptions() const {
    return Options(std::get<0>(GetParam()), Polishes(),
                   std::get<1>(GetParam()) == Method::kActiveSet);
  }
  bool Polishes() const { return std::get<1>(GetParam()) != Method::kSlsqp; }
};

TEST_P(QpSolverVariants, UnconstrainedProblemEqualsTheClosedForm) {
  testing::TestRandom random(101);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Index n = 2 + trial % 11;  // 2 .. 12
    control::QpProblem q = testing::RandomStrictlyConvexQp(random, n, 0);
    q.lower.setConstant(-1e3);
    q.upper.setConstant(1e3);
    const Eigen::VectorXd exact = -q.hessian.llt().solve(q.gradient);
    const QpSolution s = SolveQp(q, Eigen::VectorXd::Zero(n), VariantOptions());
    EXPECT_TRUE(s.converged) << "trial " << trial << ": " << ToString(s.status);
    EXPECT_LE((s.z - exact).lpNorm<Eigen::Infinity>(),
              1e-6 * std::max(1.0, exact.lpNorm<Eigen::Infinity>()))
        << "trial " << trial << ", n = " << n << ", " << s.iterations << " evaluations";
    EXPECT_NEAR(s.cost, q.Cost(exact), 1e-9 * (1.0 + std::abs(q.Cost(exact))));
    if (Polishes()) {
      // The interior optimum is the KKT point of the warm start's (empty) active set.
      EXPECT_TRUE(s.polished);
      EXPECT_EQ(s.iterations, 0);
      EXPECT_LE((s.z - exact).lpNorm<Eigen::Infinity>(),
                1e-12 * std::max(1.0, exact.lpNorm<Eigen::Infinity>()));
    }
  }
}

TEST_P(QpSolverVariants, ConstrainedSolutionSatisfiesKktAndMatchesActiveSetEnumeration) {
  testing::TestRandom random(202);
  int with_one_active = 0;
  int with_two_active = 0;
  for (int trial = 0; trial < 60; ++trial) {
    SCOPED_TRACE(::testing::Message() << "trial " << trial);
    const Eigen::Index n = 2 + trial % 5;  // 2 .. 6
    const Eigen::Index rows = trial % 4;   // 0 .. 3 general rows
    const control::QpProblem q = testing::RandomStrictlyConvexQp(random, n, rows);
    const testing::ReferenceSolution reference = testing::SolveByEnumeration(q);
    ASSERT_TRUE(reference.found);

    const QpSolution s = SolveQp(q, Eigen::VectorXd::Zero(n), VariantOptions());
    EXPECT_TRUE(s.converged) << ToString(s.status) << " after " << s.iterations;
    EXPECT_TRUE(s.feasible);
    EXPECT_LE((s.z - reference.z).lpNorm<Eigen::Infinity>(), 1e-6);

    const testing::KktReport kkt = testing::CheckKkt(q, s.z, 1e-7);
    EXPECT_LE(kkt.stationarity, 1e-6);
    EXPECT_LE(kkt.primal_violation, 1e-9);
    EXPECT_LE(kkt.complementarity, 1e-6);
    EXPECT_EQ(kkt.active, static_cast<int>(reference.active.size()));
    with_one_active += reference.active.size() >= 1 ? 1 : 0;
    with_two_active += reference.active.size() >= 2 ? 1 : 0;
  }
  // The ensemble exercises active constraints, not only interior optima.
  EXPECT_GE(with_one_active, 40);
  EXPECT_GE(with_two_active, 15);
}

TEST_P(QpSolverVariants, WarmStartAtTheOptimumReturnsIt) {
  testing::TestRandom random(303);
  for (int trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE(::testing::Message() << "trial " << trial);
    const control::QpProblem q = testing::RandomStrictlyConvexQp(random, 6, 3);
    const testing::ReferenceSolution reference = testing::SolveByEnumeration(q);
    ASSERT_TRUE(reference.found);
    const QpSolution warm = SolveQp(q, reference.z, VariantOptions());
    EXPECT_TRUE(warm.converged);
    EXPECT_LE((warm.z - reference.z).lpNorm<Eigen::Infinity>(), 1e-8);
    if (Polishes()) {
      // Recognised at once: the warm start's active set is the optimal one.
      EXPECT_TRUE(warm.polished);
      EXPECT_EQ(warm.iterations, 0);
      EXPECT_LE((warm.z - reference.z).lpNorm<Eigen::Infinity>(), 1e-12);
    } else {
      // SLSQP alone cannot stop before a line search has completed, and at the optimum its line
      // searches only see round-off; it still returns the point after a bounded number of trials.
      EXPECT_LE(warm.iterations, 40);
    }
  }
}

// RowsTimes, which takes a bound row's one term, is the product with every row bit for bit,
// zeros' signs included: bounds of either sign and at +-0, a missing bound, rows of C, and
// points with zeros of both signs.
TEST(QpSolver, ProductWithTheRowsIsTheDenseProductExactly) {
  QpProblem q;
  q.hessian = Eigen::MatrixXd::Identity(4, 4);
  q.gradient = Eigen::VectorXd::Zero(4);
  q.lower = Eigen::Vector4d(-1.0, -0.0, 0.0, -kInf);
  q.upper = Eigen::Vector4d(2.0, 0.0, 3.5, 1.0);
  for (const Eigen::Index rows_of_c : {0, 1, 3}) {
    q.inequality_matrix = Eigen::MatrixXd::Zero(rows_of_c, 4);
    q.inequality_bound = Eigen::VectorXd::Ones(rows_of_c);
    for (Eigen::Index k = 0; k < rows_of_c; ++k) {
      q.inequality_matrix.row(k) << 1.0, -0.5 * static_cast<double>(k), -1.0, 0.25;
    }
    const internal::ConstraintRows rows = internal::AllRows(q);
    ASSERT_EQ(rows.bound_variable.size(), 7u);
    for (const Eigen::Vector4d& x :
         {Eigen::Vector4d(0.3, -0.0, 0.0, -2.0), Eigen::Vector4d(-0.0, 0.0, -0.0, 0.0),
          Eigen::Vector4d(1e-300, -7.0, 2.5, -0.0)}) {
      const Eigen::VectorXd dense = rows.a * Eigen::VectorXd(x);
      Eigen::VectorXd product(rows.b.size());
      internal::RowsTimes(rows, x, product);
      for (Eigen::Index k = 0; k < dense.size(); ++k) {
        EXPECT_EQ(product(k), dense(k)) << "row " << k;
        EXPECT_EQ(std::signbit(product(k)), std::signbit(dense(k))) << "row " << k;
      }
    }
  }
}

TEST(QpSolver, WarmStartFromTheSolutionNeedsNoIterations) {
  testing::TestRandom random(304);
  for (int trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE(::testing::Message() << "trial " << trial);
    const control::QpProblem q = testing::RandomStrictlyConvexQp(random, 6, 3);
    const QpSolution cold = SolveQp(q, Eigen::VectorXd::Zero(6));
    ASSERT_TRUE(cold.converged);
    const QpSolution warm = SolveQp(q, cold.z);
    EXPECT_TRUE(warm.converged);
    EXPECT_EQ(warm.iterations, 0);
    EXPECT_LE((warm.z - cold.z).lpNorm<Eigen::Infinity>(), 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllScalings, QpSolverVariants,
    ::testing::Combine(
        ::testing::Values(QpScaling::kNone, QpScaling::kDiagonal, QpScaling::kCholesky),
        ::testing::Values(Method::kSlsqp, Method::kPolishedSlsqp, Method::kActiveSet)),
    [](const auto& info) { return Name(std::get<0>(info.param)) + Name(std::get<1>(info.param)); });

// The MPC's size (n = 2 H_u = 12, a box and 10 general rows; warm starts at 0 and at random points
// of the box, infeasible for some rows, where the active set restarts from 0): the active set's
// solution satisfies the KKT conditions to 1e-9 and equals SLSQP's with polishing, to round-off
// where that was polished too.
TEST(QpSolver, ActiveSetSatisfiesKktAndMatchesPolishedSlsqpAtTheMpcSize) {
  testing::TestRandom random(606);
  int without_slsqp = 0;
  int with_three_active = 0;
  int both_polished = 0;
  for (int trial = 0; trial < 40; ++trial) {
    SCOPED_TRACE(::testing::Message() << "trial " << trial);
    const control::QpProblem q = testing::RandomStrictlyConvexQp(random, 12, 10);
    Eigen::VectorXd start = Eigen::VectorXd::Zero(12);
    if (trial % 2 == 1) {
      for (Eigen::Index j = 0; j < 12; ++j) start(j) = random.Uniform(q.lower(j), q.upper(j));
    }
    const QpSolution active = SolveQp(q, start, Options(QpScaling::kCholesky));
    const QpSolution slsqp =
        SolveQp(q, start, Options(QpScaling::kCholesky, /*polish=*/true, /*active_set=*/false));
    ASSERT_TRUE(active.converged) << ToString(active.status);
    ASSERT_TRUE(slsqp.converged) << ToString(slsqp.status);
    EXPECT_TRUE(active.polished);
    without_slsqp += active.iterations == 0 ? 1 : 0;

    const testing::KktReport kkt = testing::CheckKkt(q, active.z, 1e-9);
    EXPECT_LE(kkt.stationarity, 1e-9);
    EXPECT_LE(kkt.primal_violation, 1e-9);
    EXPECT_LE(kkt.complementarity, 1e-9);
    with_three_active += kkt.active >= 3 ? 1 : 0;

    const double difference = (active.z - slsqp.z).lpNorm<Eigen::Infinity>();
    EXPECT_LE(difference, slsqp.polished ? 1e-12 : 1e-6);
    EXPECT_LE(active.cost, slsqp.cost + 1e-12 * (1.0 + std::abs(slsqp.cost)));
    both_polished += slsqp.polished ? 1 : 0;
  }
  // The active set solved every problem itself, and the ensemble has active constraints.
  EXPECT_EQ(without_slsqp, 40);
  EXPECT_GE(with_three_active, 20);
  EXPECT_GE(both_polished, 30);
}

TEST(QpSolver, IterationCapAppliesToTheActiveSetToo) {
  // 0 is strictly feasible, so an optimum with active constraints needs at least two active-set
  // iterations from it (a step that is blocked, then the solve on the new working set); with a cap
  // of one, the active set gives up and SLSQP, after its one evaluation, too.
  testing::TestRandom random(707);
  int capped = 0;
  for (int trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE(::testing::Message() << "trial " << trial);
    const control::QpProblem q = testing::RandomStrictlyConvexQp(random, 6, 3);
    const testing::ReferenceSolution reference = testing::SolveByEnumeration(q);
    ASSERT_TRUE(reference.found);
    if (reference.active.empty()) continue;
    QpSolverOptions options;
    options.max_iterations = 1;
    const QpSolution s = SolveQp(q, Eigen::VectorXd::Zero(6), options);
    EXPECT_EQ(s.status, QpStatus::kMaxIterations);
    EXPECT_EQ(s.iterations, 1);
    EXPECT_FALSE(s.converged);
    EXPECT_FALSE(s.polished);
    ++capped;
  }
  EXPECT_GE(capped, 5);
}

control::QpProblem TwoVariableProblem() {
  control::QpProblem q;
  q.hessian = Eigen::Matrix2d::Identity();
  q.gradient = Eigen::Vector2d(-1.0, -1.0);
  q.lower = Eigen::Vector2d(-10.0, -10.0);
  q.upper = Eigen::Vector2d(10.0, 10.0);
  q.inequality_matrix.resize(0, 2);
  q.inequality_bound.resize(0);
  return q;
}

TEST(QpSolver, WarmStartOutsideTheBoxIsClippedIntoIt) {
  control::QpProblem q = TwoVariableProblem();
  q.upper = Eigen::Vector2d(0.5, 10.0);
  const QpSolution s = SolveQp(q, Eigen::Vector2d(50.0, -50.0));
  EXPECT_TRUE(s.converged);
  EXPECT_NEAR(s.z(0), 0.5, 1e-9);
  EXPECT_NEAR(s.z(1), 1.0, 1e-9);
}

TEST(QpSolver, InfeasibleProblemIsReportedNotThrown) {
  control::QpProblem q = TwoVariableProblem();
  q.inequality_matrix.resize(2, 2);
  q.inequality_matrix << 1.0, 0.0, -1.0, 0.0;  // z0 <= -1 and z0 >= 1
  q.inequality_bound = Eigen::Vector2d(-1.0, -1.0);
  for (const QpScaling scaling : {QpScaling::kNone, QpScaling::kDiagonal, QpScaling::kCholesky}) {
    QpSolution s;
    EXPECT_NO_THROW(s = SolveQp(q, Eigen::Vector2d::Zero(), Options(scaling))) << Name(scaling);
    EXPECT_FALSE(s.converged) << Name(scaling);
    EXPECT_FALSE(s.feasible) << Name(scaling);
    EXPECT_GE(s.max_violation, 0.9) << Name(scaling);
    EXPECT_EQ(s.status, QpStatus::kInfeasible) << Name(scaling) << ": " << ToString(s.status);
    EXPECT_EQ(s.method, QpMethod::kSlsqp) << Name(scaling);
    ASSERT_EQ(s.z.size(), 2);
    EXPECT_TRUE(s.z.allFinite());
  }
}

TEST(QpSolver, EmptyBoxIsReportedAsInvalid) {
  control::QpProblem q = TwoVariableProblem();
  q.lower(1) = 1.0;
  q.upper(1) = 0.0;
  const QpSolution s = SolveQp(q, Eigen::Vector2d::Zero());
  EXPECT_EQ(s.status, QpStatus::kInvalidProblem);
  EXPECT_EQ(s.method, QpMethod::kNone);
  EXPECT_FALSE(s.converged);
  EXPECT_FALSE(s.feasible);
}

TEST(QpSolver, NonFiniteDataIsReportedAsInvalidWithoutThrowing) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int which = 0; which < 5; ++which) {
    control::QpProblem q = TwoVariableProblem();
    q.inequality_matrix = Eigen::RowVector2d(1.0, 1.0);
    q.inequality_bound = Eigen::VectorXd::Constant(1, 1.0);
    switch (which) {
      case 0:
        q.hessian(0, 1) = q.hessian(1, 0) = nan;
        break;
      case 1:
        q.gradient(1) = nan;
        break;
      case 2:
        q.lower(0) = nan;
        break;
      case 3:
        q.inequality_matrix(0, 1) = kInf;
        break;
      case 4:
        q.inequality_bound(0) = nan;
        break;
    }
    QpSolution s;
    EXPECT_NO_THROW(s = SolveQp(q, Eigen::Vector2d::Zero())) << "case " << which;
    EXPECT_EQ(s.status, QpStatus::kInvalidProblem) << "case " << which;
    EXPECT_FALSE(s.converged) << "case " << which;
    EXPECT_EQ(s.z.size(), 2);
  }
  // A NaN warm start is data too: it is replaced by 0 and the solve proceeds.
  const QpSolution s = SolveQp(TwoVariableProblem(), Eigen::Vector2d(nan, 1.0));
  EXPECT_TRUE(s.converged);
  EXPECT_NEAR(s.z(0), 1.0, 1e-9);
}

TEST(QpSolver, IterationCapGivesANonConvergedFeasiblePoint) {
  testing::TestRandom random(404);
  control::QpProblem q = testing::RandomStrictlyConvexQp(random, 6, 2);
  q.hessian.diagonal().array() *= Eigen::ArrayXd::LinSpaced(6, 1.0, 1e4);  // badly scaled for kNone
  QpSolverOptions options;
  options.scaling = QpScaling::kNone;
  options.polish = false;
  options.max_iterations = 2;
  const QpSolution s = SolveQp(q, Eigen::VectorXd::Zero(6), options);
  EXPECT_EQ(s.status, QpStatus::kMaxIterations);
  EXPECT_EQ(s.iterations, 2);
  EXPECT_FALSE(s.converged);
  EXPECT_TRUE(s.feasible);  // the best feasible point seen (0 is feasible)
  EXPECT_LE(s.cost, q.Cost(Eigen::VectorXd::Zero(6)));
}

TEST(QpSolver, InfiniteBoundsAndRowsAreNoConstraint) {
  control::QpProblem q = TwoVariableProblem();
  q.lower.setConstant(-kInf);
  q.upper.setConstant(kInf);
  q.inequality_matrix = Eigen::RowVector2d(1.0, 0.0);
  q.inequality_bound = Eigen::VectorXd::Constant(1, kInf);
  for (const QpScaling scaling : {QpScaling::kNone, QpScaling::kDiagonal, QpScaling::kCholesky}) {
    const QpSolution s = SolveQp(q, Eigen::Vector2d::Zero(), Options(scaling));
    EXPECT_TRUE(s.converged) << Name(scaling);
    EXPECT_LE((s.z - Eigen::Vector2d(1.0, 1.0)).norm(), 1e-9) << Name(scaling);
  }
}

TEST(QpSolver, SingularHessianFallsBackFromCholesky) {
  // A linear programme in z1 (H = 0 there): the optimum sits on the bound.
  control::QpProblem q = TwoVariableProblem();
  q.hessian(1, 1) = 0.0;
  q.upper(1) = 2.0;
  for (const bool polish : {false, true}) {
    const QpSolution s = SolveQp(q, Eigen::Vector2d::Zero(), Options(QpScaling::kCholesky, polish));
    EXPECT_TRUE(s.converged) << ToString(s.status);
    EXPECT_GT(s.iterations, 0);  // the empty active set has a singular KKT matrix: SLSQP runs
    EXPECT_NEAR(s.z(0), 1.0, 1e-7);
    EXPECT_NEAR(s.z(1), 2.0, 1e-9);
    EXPECT_EQ(s.polished, polish);
  }
}

TEST(QpSolver, ReportsTheMethodThatGaveTheSolution) {
  testing::TestRandom random(808);
  const control::QpProblem q = testing::RandomStrictlyConvexQp(random, 6, 3);
  const QpSolution cold = SolveQp(q, Eigen::VectorXd::Zero(6));
  ASSERT_EQ(cold.status, QpStatus::kSolved);
  EXPECT_EQ(cold.method, QpMethod::kActiveSet);
  EXPECT_EQ(cold.slsqp_result, 0);  // SLSQP did not run: no NLopt code to report
  // Without the active set, a warm start at the optimum is certified by its polish.
  const QpSolution polished =
      SolveQp(q, cold.z, Options(QpScaling::kCholesky, /*polish=*/true, /*active_set=*/false));
  EXPECT_EQ(polished.status, QpStatus::kSolved);
  EXPECT_EQ(polished.method, QpMethod::kPolished);
  EXPECT_EQ(polished.iterations, 0);
  // Without polishing only SLSQP runs, and its NLopt code stays available as a diagnostic.
  const QpSolution slsqp =
      SolveQp(q, Eigen::VectorXd::Zero(6), Options(QpScaling::kCholesky, /*polish=*/false));
  EXPECT_EQ(slsqp.status, QpStatus::kSolved);
  EXPECT_EQ(slsqp.method, QpMethod::kSlsqp);
  EXPECT_GT(slsqp.iterations, 0);
  EXPECT_GE(slsqp.slsqp_result, 1);  // one of NLopt's success codes, 1 .. 4
  EXPECT_LE(slsqp.slsqp_result, 4);
}

TEST(QpSolver, IsDeterministic) {
  testing::TestRandom random(505);
  const control::QpProblem q = testing::RandomStrictlyConvexQp(random, 6, 3);
  const QpSolution a = SolveQp(q, Eigen::VectorXd::Zero(6));
  const QpSolution b = SolveQp(q, Eigen::VectorXd::Zero(6));
  EXPECT_EQ(a.z, b.z);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.method, b.method);
  EXPECT_EQ(a.cost, b.cost);
}

TEST(QpSolver, MismatchedDimensionsThrow) {
  control::QpProblem q = TwoVariableProblem();
  q.lower = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(SolveQp(q, Eigen::Vector2d::Zero()), std::invalid_argument);
}

TEST(QpSolver, StatusNamesAreReadable) {
  EXPECT_STREQ(ToString(QpStatus::kMaxIterations), "max iterations");
  EXPECT_STREQ(ToString(QpStatus::kInvalidProblem), "invalid problem");
  EXPECT_STREQ(ToString(static_cast<QpStatus>(42)), "unknown");
  EXPECT_STREQ(ToString(QpMethod::kActiveSet), "active set");
  EXPECT_STREQ(ToString(static_cast<QpMethod>(42)), "unknown");
}

}  // namespace
}  // namespace curesim::control
