// The series of small_argument_exp.hpp against the library's exp and expm1 over their whole
// range, and coefficient-wise on an Eigen array as on doubles.
#include "curesim/plant/small_argument_exp.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "curesim/plant/physics.hpp"

namespace curesim::plant {
namespace {

constexpr double kUlp = std::numeric_limits<double>::epsilon();

TEST(SmallArgumentExp, ExpIsWithinAnUlpOfTheLibrarys) {
  const int points = 100000;
  for (int i = -points; i <= points; ++i) {
    const double x = kSmallArgument * i / points;
    const double exact = std::exp(x);
    EXPECT_LE(std::abs(ExpOfSmall(x) - exact), kUlp * exact) << x;
  }
  EXPECT_EQ(ExpOfSmall(0.0), 1.0);
}

TEST(SmallArgumentExp, OneMinusExpOverYIsWithinTwoUlpOfTheLibrarys) {
  // plant::OneMinusExpOverY, -expm1(-y) / y, is itself within about 1.5 ulp.
  const int points = 100000;
  for (int i = 0; i <= points; ++i) {
    const double y = kSmallArgument * i / points;
    const double reference = plant::OneMinusExpOverY(y);
    EXPECT_LE(std::abs(OneMinusExpOverYOfSmall(y) - reference), 2.0 * kUlp * reference) << y;
  }
  EXPECT_EQ(OneMinusExpOverYOfSmall(0.0), 1.0);
}

TEST(SmallArgumentExp, ArraysAreEvaluatedAsDoubles) {
  const Eigen::ArrayXd x = Eigen::ArrayXd::LinSpaced(33, -kSmallArgument, kSmallArgument);
  const Eigen::ArrayXd e = ExpOfSmall<Eigen::ArrayXd>(x);
  const Eigen::ArrayXd f = OneMinusExpOverYOfSmall<Eigen::ArrayXd>(x.abs());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    EXPECT_EQ(e[i], ExpOfSmall(x[i])) << i;
    EXPECT_EQ(f[i], OneMinusExpOverYOfSmall(std::abs(x[i]))) << i;
  }
}

}  // namespace
}  // namespace curesim::plant
