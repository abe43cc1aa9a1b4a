// The reduced one-step map and its linearisation (paper Eqs. 14-20, corrected): A and B against
// central finite differences of the map, on random configurations of the default panel.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "curesim/control/reduced_cure_model.hpp"
#include "support/qp_reference.hpp"

namespace curesim::control {
namespace {

constexpr double kDistance = 0.05;
constexpr double kPhotonEnergy = 327744.0;
const double kKappa = -0.186 * std::sqrt(0.6 * 10.0 * 85.0);  // about -4.2
constexpr double kControlPeriod = 0.05;

Eigen::VectorXd DefaultCells() {
  Eigen::VectorXd x(140);
  for (Eigen::Index j = 0; j < x.size(); ++j) x(j) = (static_cast<double>(j) + 0.5) * 0.01;
  return x;
}

ReducedCureModel DefaultModel() {
  return ReducedCureModel(TriangularSource(DefaultCells(), AreaMatchedHalfWidth(kDistance)), kKappa,
                          kControlPeriod);
}

// Distance from x_a to the nearest kink of any cell's triangle (s = 0 or |s| = w).
double DistanceToKinks(const TriangularSource& source, double position) {
  double distance = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < source.num_cells(); ++j) {
    const double s = std::abs(source.cell_centres()(j) - position);
    distance = std::min({distance, s, std::abs(s - source.half_width())});
  }
  return distance;
}

struct Configuration {
  Eigen::VectorXd monomer;
  Eigen::VectorXd gain;
  SourceInput input;
};

Configuration RandomConfiguration(testing::TestRandom& random, const TriangularSource& source) {
  Configuration c;
  const Eigen::Index n = source.num_cells();
  c.monomer = random.Uniform(n, 0.3, 1.0);
  c.gain = SourceGain(random.Uniform(n, 0.5, 1.5), random.Uniform(n, 0.5, 1.0));
  const double u_max = AmplitudeFromPower(300.0, kDistance, kPhotonEnergy);
  do {
    c.input = SourceInput(random.Uniform(0.05, u_max), random.Uniform(0.2, 1.2));
  } while (DistanceToKinks(source, c.input(kPosition)) < 1e-4);
  return c;
}

// max |fd - analytic| <= tol * max |analytic| per column, and the zero pattern agrees.
void ExpectColumnsClose(const Eigen::MatrixXd& analytic, const Eigen::MatrixXd& fd, double tol) {
  ASSERT_EQ(analytic.rows(), fd.rows());
  ASSERT_EQ(analytic.cols(), fd.cols());
  for (Eigen::Index c = 0; c < analytic.cols(); ++c) {
    const double scale = analytic.col(c).lpNorm<Eigen::Infinity>();
    ASSERT_GT(scale, 0.0);
    EXPECT_LE((analytic.col(c) - fd.col(c)).lpNorm<Eigen::Infinity>(), tol * scale)
        << "column " << c;
    for (Eigen::Index r = 0; r < analytic.rows(); ++r) {
      if (analytic(r, c) == 0.0) {
        EXPECT_LE(std::abs(fd(r, c)), 1e-12 * scale) << "row " << r;
      }
    }
  }
}

TEST(LinearisedCureModel, ReducedStepIsForwardEulerOfTheSquareRootKinetics) {
  const ReducedCureModel model = DefaultModel();
  const Eigen::VectorXd gain = Eigen::VectorXd::Ones(140);
  const SourceInput input(0.3, 0.705);  // on cell 70
  Eigen::VectorXd m = Eigen::VectorXd::Ones(140);
  for (int i = 0; i < 10; ++i) m = model.Step(m, gain, input);
  // Stationary source: m = (1 + kappa dt u)^n, the Euler solution of dm/dt = kappa u m.
  EXPECT_NEAR(m(70), std::pow(1.0 + kKappa * kControlPeriod * 0.3, 10), 1e-14);
  const double u_71 = 0.3 * (1.0 - 0.01 / model.source().half_width());
  EXPECT_NEAR(m(71), std::pow(1.0 + kKappa * kControlPeriod * u_71, 10), 1e-14);
  EXPECT_EQ(m(20), 1.0);  // outside the footprint nothing happens
}

TEST(LinearisedCureModel, IsExactAtTheLinearisationPoint) {
  const ReducedCureModel model = DefaultModel();
  testing::TestRandom random(7);
  const Configuration c = RandomConfiguration(random, model.source());
  const LinearCureModel linear = model.Linearise(c.monomer, c.gain, c.input);
  const Eigen::VectorXd exact = model.Step(c.monomer, c.gain, c.input);
  EXPECT_LE((linear.a.cwiseProduct(c.monomer) - exact).lpNorm<Eigen::Infinity>(), 1e-15);
}

TEST(LinearisedCureModel, AAndBEqualCentralDifferencesOfTheReducedStep) {
  const ReducedCureModel model = DefaultModel();
  testing::TestRandom random(20240611);
  for (int trial = 0; trial < 12; ++trial) {
    SCOPED_TRACE(::testing::Message() << "trial " << trial);
    const Configuration c = RandomConfiguration(random, model.source());
    const LinearCureModel linear = model.Linearise(c.monomer, c.gain, c.input);
    const Eigen::Index n = c.monomer.size();

    // d f / d m: A is diagonal, so one perturbation per cell.
    const double h_m = 1e-6;
    Eigen::MatrixXd fd_a(n, n);
    for (Eigen::Index j = 0; j < n; ++j) {
      Eigen::VectorXd plus = c.monomer, minus = c.monomer;
      plus(j) += h_m;
      minus(j) -= h_m;
      fd_a.col(j) =
          (model.Step(plus, c.gain, c.input) - model.Step(minus, c.gain, c.input)) / (2.0 * h_m);
    }
    const Eigen::MatrixXd dense_a = linear.a.asDiagonal();
    EXPECT_LE((fd_a - dense_a).lpNorm<Eigen::Infinity>(), 1e-6 * dense_a.lpNorm<Eigen::Infinity>());
    for (Eigen::Index j = 0; j < n; ++j) {
      EXPECT_NEAR(fd_a(j, j), linear.a(j), 1e-6 * std::abs(linear.a(j)));
    }

    // d f / d U at m0. The map is linear in u_m, and in x_a between kinks, so the steps only need
    // to stay inside the kink-free interval (>= 1e-4 m wide); larger steps keep round-off down.
    const Eigen::Vector2d h_u(1e-4, 5e-5);
    Eigen::MatrixXd fd_b(n, 2);
    for (Eigen::Index k = 0; k < 2; ++k) {
      SourceInput plus = c.input, minus = c.input;
      plus(k) += h_u(k);
      minus(k) -= h_u(k);
      fd_b.col(k) = (model.Step(c.monomer, c.gain, plus) - model.Step(c.monomer, c.gain, minus)) /
                    (2.0 * h_u(k));
    }
    ExpectColumnsClose(linear.b, fd_b, 1e-6);
    for (Eigen::Index j = 0; j < n; ++j) {
      for (Eigen::Index k = 0; k < 2; ++k) {
        if (linear.b(j, k) != 0.0) {
          EXPECT_NEAR(fd_b(j, k), linear.b(j, k), 1e-6 * std::abs(linear.b(j, k)))
              << "cell " << j << " input " << k;
        }
      }
    }
  }
}

TEST(LinearisedCureModel, BCarriesTheFactorKappaDtAndTheRootOfAbsorption) {
  const ReducedCureModel model = DefaultModel();
  const Eigen::VectorXd monomer = Eigen::VectorXd::Constant(140, 0.8);
  const Eigen::VectorXd gain = SourceGain(Eigen::VectorXd::Constant(140, 0.25),
                                          Eigen::VectorXd::Ones(140));  // sqrt(0.25) = 0.5
  const LinearCureModel linear = model.Linearise(monomer, gain, SourceInput(0.3, 0.705));
  const double w = model.source().half_width();
  // Cell 72 lies 0.02 m right of the source.
  EXPECT_NEAR(linear.b(72, kAmplitude), kKappa * kControlPeriod * 0.8 * 0.5 * (1.0 - 0.02 / w),
              1e-15);
  EXPECT_NEAR(linear.b(72, kPosition), kKappa * kControlPeriod * 0.8 * 0.5 * 0.3 / w, 1e-15);
  EXPECT_NEAR(linear.b(68, kPosition), -linear.b(72, kPosition), 1e-15);
}

TEST(LinearisedCureModel, FootprintHoldsEveryNonZeroRowOfB) {
  const ReducedCureModel model = DefaultModel();
  testing::TestRandom random(3);
  const Configuration c = RandomConfiguration(random, model.source());
  const LinearCureModel linear = model.Linearise(c.monomer, c.gain, c.input);
  Eigen::VectorXd rows = linear.b.rowwise().norm();
  for (const Eigen::Index j : linear.footprint) rows(j) = 0.0;
  EXPECT_EQ(rows.norm(), 0.0);
  EXPECT_LE(linear.footprint.size(), 32u);
}

// The pitfall of model.md section 4: at zero power the position channel of B vanishes.
TEST(LinearisedCureModel, PositionChannelVanishesAtZeroPower) {
  const ReducedCureModel model = DefaultModel();
  const LinearCureModel linear = model.Linearise(Eigen::VectorXd::Ones(140),
                                                 Eigen::VectorXd::Ones(140), SourceInput(0.0, 0.7));
  EXPECT_EQ(linear.b.col(kPosition).norm(), 0.0);
  EXPECT_GT(linear.b.col(kAmplitude).norm(), 0.0);
  EXPECT_EQ((linear.a.array() - 1.0).abs().maxCoeff(), 0.0);
}

// A and B, computed on the footprint only, are the whole-vector formulas of the header bit for
// bit, A = 1 + kappa dt_c u(U0) and B = diag(kappa dt_c m0) [du/du_m, du/dx_a], on the strip's
// triangle and on the panel's per-cell triangles.
TEST(LinearisedCureModel, LinearisationIsTheWholeVectorFormulaExactly) {
  Eigen::VectorXd dy(140);
  for (Eigen::Index j = 0; j < 140; ++j) dy(j) = 0.002 * static_cast<double>(j % 40) - 0.04;
  const double w = AreaMatchedHalfWidth(kDistance);
  const ReducedCureModel strip = DefaultModel();
  const ReducedCureModel panel(
      TriangularSource::AcrossThePass(DefaultCells(), dy, kDistance, w, 0.2), kKappa,
      kControlPeriod);
  testing::TestRandom random(7);
  for (const ReducedCureModel* model : {&strip, &panel}) {
    for (int trial = 0; trial < 5; ++trial) {
      const Configuration c = RandomConfiguration(random, model->source());
      const LinearCureModel linear = model->Linearise(c.monomer, c.gain, c.input);
      const double k_dt = kKappa * kControlPeriod;
      const Eigen::VectorXd a =
          (1.0 + k_dt * model->source().Evaluate(c.gain, c.input).array()).matrix();
      const Eigen::MatrixXd b =
          (k_dt * c.monomer).asDiagonal() * model->source().Jacobian(c.gain, c.input);
      EXPECT_EQ(linear.a, a);
      EXPECT_EQ(linear.b, b);
    }
  }
}

TEST(LinearisedCureModel, RejectsMismatchedSizesAndBadParameters) {
  const ReducedCureModel model = DefaultModel();
  EXPECT_THROW(model.Step(Eigen::VectorXd::Ones(3), Eigen::VectorXd::Ones(140), SourceInput(0, 0)),
               std::invalid_argument);
  EXPECT_THROW(
      model.Linearise(Eigen::VectorXd::Ones(140), Eigen::VectorXd::Ones(5), SourceInput(0, 0)),
      std::invalid_argument);
  EXPECT_THROW(ReducedCureModel(TriangularSource(DefaultCells(), 0.1), kKappa, 0.0),
               std::invalid_argument);
  try {
    const ReducedCureModel bad(TriangularSource(DefaultCells(), 0.1), kKappa, -1e-3);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "ReducedCureModel: control period = -0.001 s must be finite and > 0");
  }
}

}  // namespace
}  // namespace curesim::control
