// Parameter draws (config/parameter_draws.hpp): the generator pinned to splitmix64 and to values
// computed independently (a Python transcription of the header's formulas), the inverse normal CDF
// against high-precision quantiles (mpmath, 80 digits), what a draw depends on, the moments of
// each distribution within sampling error, and the Latin hypercube's strata.
//
// The sample moments are of fixed seeds, so each test passes or fails deterministically; the
// bounds are 4 standard errors of the statistic, so a correct generator with another seed would
// fail them with probability below 1e-4.
#include "curesim/config/parameter_draws.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace curesim::config {
namespace {

constexpr std::size_t kMomentCount = 20000;

std::vector<double> Column(const std::vector<std::vector<double>>& rows, std::size_t k) {
  std::vector<double> column;
  for (const auto& row : rows) column.push_back(row.at(k));
  return column;
}

double Mean(const std::vector<double>& x) {
  double sum = 0.0;
  for (const double v : x) sum += v;
  return sum / static_cast<double>(x.size());
}

double SampleStd(const std::vector<double>& x) {
  const double mean = Mean(x);
  double squares = 0.0;
  for (const double v : x) squares += (v - mean) * (v - mean);
  return std::sqrt(squares / static_cast<double>(x.size() - 1));
}

double Median(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  const std::size_t n = x.size();
  return n % 2 == 1 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

std::vector<double> Draw(const Distribution& distribution, SamplingMethod method,
                         std::size_t count = kMomentCount, std::uint64_t seed = 11) {
  return Column(DrawParameters({{"material.enthalpy", distribution}}, count, seed, method), 0);
}

TEST(ParameterDraws, GeneratorIsSplitmix64AndFnv1a) {
  // splitmix64 started at 0: its first output is the published 0xe220a8397b1dcdaf.
  EXPECT_EQ(StreamBits(0, 0), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(KeyHash(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(KeyHash("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(UnitUniform(0), std::ldexp(1.0, -54));
  EXPECT_EQ(UnitUniform(~std::uint64_t{0}), 1.0 - std::ldexp(1.0, -54));
}

// The values of a Python transcription of the header's formulas: bit for bit.
TEST(ParameterDraws, UnitSamplesArePinnedToAnIndependentTranscription) {
  const auto random = UnitSamples({"material.enthalpy"}, 3, 7, SamplingMethod::kRandom);
  EXPECT_EQ(random[0][0], 0x1.f8322097c0090p-1);
  EXPECT_EQ(random[1][0], 0x1.937f537ec7396p-3);
  EXPECT_EQ(random[2][0], 0x1.8c09bc29e6dbbp-2);
  EXPECT_EQ(StratumPermutation(7, "material.enthalpy", 10),
            (std::vector<std::size_t>{6, 7, 0, 1, 2, 8, 3, 4, 5, 9}));
  const auto latin = UnitSamples({"material.enthalpy"}, 10, 7, SamplingMethod::kLatinHypercube);
  EXPECT_EQ(latin[0][0], 0x1.659e9cdbf99a8p-1);
  EXPECT_EQ(latin[1][0], 0x1.707cc87cc4fb1p-1);
  EXPECT_EQ(latin[2][0], 0x1.3cd49687ebe2fp-5);
}

TEST(InverseNormalCdf, MatchesHighPrecisionQuantilesTo1e12) {
  EXPECT_EQ(InverseNormalCdf(0.5), 0.0);
  struct Case {
    double p;
    double x;  // Phi^-1 of the double p, mpmath at 80 digits
  };
  for (const Case& c : {Case{0.975, 1.959963984540054}, Case{0.3, -0.524400512708040816},
                        Case{0.02425, -1.97296105131188484},  // Acklam's region boundary
                        Case{1e-10, -6.36134090240405620}, Case{1e-20, -9.26234008979840758},
                        Case{1e-100, -21.2734535609653243}, Case{1e-300, -37.0470962993611992}}) {
    SCOPED_TRACE(c.p);
    EXPECT_NEAR(InverseNormalCdf(c.p), c.x, 1e-12);
  }
  // 1 - 2^-34 (exact, about 1 - 5.8e-11): the upper tail.
  EXPECT_NEAR(InverseNormalCdf(1.0 - std::ldexp(1.0, -34)), 6.44393452653856422, 1e-12);
  EXPECT_EQ(InverseNormalCdf(0.0), -std::numeric_limits<double>::infinity());
  EXPECT_EQ(InverseNormalCdf(1.0), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(InverseNormalCdf(-0.1)));
  EXPECT_TRUE(std::isnan(InverseNormalCdf(1.5)));
  EXPECT_TRUE(std::isnan(InverseNormalCdf(std::numeric_limits<double>::quiet_NaN())));
}

TEST(InverseNormalCdf, IsAntisymmetric) {
  // Where 1 - p is exact, exactly; elsewhere within the rounding of 1 - p.
  for (int e = 1; e <= 52; ++e) {
    const double p = std::ldexp(1.0, -e);
    EXPECT_EQ(InverseNormalCdf(1.0 - p), -InverseNormalCdf(p)) << p;
  }
  for (const double p : {0.3, 0.1, 0.025, 0.4999}) {
    EXPECT_NEAR(InverseNormalCdf(1.0 - p), -InverseNormalCdf(p), 1e-12) << p;
  }
}

// Over the whole range, tails included: Phi^-1(p) is off by (Phi(x) - p) / Phi'(x) to first
// order, which stays within the rounding of x and of erfc near x (a few ulps of x).
TEST(InverseNormalCdf, InvertsTheNormalCdfWithinAFewUlpsOfX) {
  for (double log10_p = -300.0; log10_p < std::log10(0.5); log10_p += 0.37) {
    const double p = std::pow(10.0, log10_p);
    const double x = InverseNormalCdf(p);
    const double cdf = 0.5 * std::erfc(-x / std::sqrt(2.0));
    const double density = std::exp(-0.5 * x * x) / std::sqrt(2.0 * std::acos(-1.0));
    EXPECT_LT(std::abs((cdf - p) / density), 1e-14 * std::max(1.0, std::abs(x))) << "p = " << p;
  }
}

TEST(ParameterDraws, SameFileGivesTheSameDrawsAndAnotherSeedOthers) {
  const std::vector<ParameterDraw> draws = {
      {"material.enthalpy", NormalDistribution{8.0e4, 4.0e3}},
      {"source.distance", UniformDistribution{0.045, 0.055}},
      {"material.kp_over_sqrt_kt", LogNormalDistribution{0.186, 0.2}}};
  for (const SamplingMethod method : {SamplingMethod::kRandom, SamplingMethod::kLatinHypercube}) {
    const auto a = DrawParameters(draws, 50, 7, method);
    EXPECT_EQ(a, DrawParameters(draws, 50, 7, method));
    const auto b = DrawParameters(draws, 50, 8, method);
    std::size_t equal = 0;
    for (std::size_t i = 0; i < 50; ++i) {
      for (std::size_t k = 0; k < 3; ++k) equal += a[i][k] == b[i][k] ? 1 : 0;
    }
    EXPECT_EQ(equal, 0u);
  }
}

// Guaranteed: a key's unit samples depend on (seed, key name, index), and for the Latin hypercube
// on the count, never on the other keys, their order or the distributions.
TEST(ParameterDraws, EachKeysDrawsDependOnlyOnSeedKeyAndIndex) {
  for (const SamplingMethod method : {SamplingMethod::kRandom, SamplingMethod::kLatinHypercube}) {
    const auto two = UnitSamples({"a.x", "b.y"}, 40, 3, method);
    const auto three = UnitSamples({"c.z", "b.y", "a.x"}, 40, 3, method);
    EXPECT_EQ(Column(two, 0), Column(three, 2));
    EXPECT_EQ(Column(two, 1), Column(three, 1));
    EXPECT_NE(Column(two, 0), Column(two, 1)) << "keys have their own streams";

    // Another distribution of b.y: a.x unchanged, b.y the same quantiles (common random numbers).
    const auto one = DrawParameters(
        {{"a.x", NormalDistribution{1, 2}}, {"b.y", UniformDistribution{0, 1}}}, 40, 3, method);
    const auto other = DrawParameters(
        {{"a.x", NormalDistribution{1, 2}}, {"b.y", UniformDistribution{10, 20}}}, 40, 3, method);
    EXPECT_EQ(Column(one, 0), Column(other, 0));
    for (std::size_t i = 0; i < 40; ++i) EXPECT_NEAR(other[i][1], 10 + 10 * one[i][1], 1e-12);
  }
  // Random sampling: a larger count extends a smaller one.
  const auto small = UnitSamples({"a.x"}, 10, 3, SamplingMethod::kRandom);
  const auto large = UnitSamples({"a.x"}, 25, 3, SamplingMethod::kRandom);
  EXPECT_TRUE(std::equal(small.begin(), small.end(), large.begin()));
}

TEST(ParameterDraws, NormalMomentsWithinSamplingError) {
  const double mu = 8.0e4;
  const double sigma = 4.0e3;
  for (const SamplingMethod method : {SamplingMethod::kRandom, SamplingMethod::kLatinHypercube}) {
    const auto x = Draw(NormalDistribution{mu, sigma}, method);
    const double n = static_cast<double>(x.size());
    EXPECT_LT(std::abs(Mean(x) - mu), 4.0 * sigma / std::sqrt(n));
    EXPECT_NEAR(SampleStd(x) / sigma, 1.0, 0.04);
  }
}

TEST(ParameterDraws, UniformDrawsStayInTheHalfOpenIntervalWithItsMoments) {
  const double a = 0.045;
  const double b = 0.055;
  for (const SamplingMethod method : {SamplingMethod::kRandom, SamplingMethod::kLatinHypercube}) {
    const auto x = Draw(UniformDistribution{a, b}, method);
    const double n = static_cast<double>(x.size());
    for (const double v : x) {
      ASSERT_GE(v, a);
      ASSERT_LT(v, b);
    }
    const double variance = (b - a) * (b - a) / 12.0;
    EXPECT_LT(std::abs(Mean(x) - 0.5 * (a + b)), 4.0 * std::sqrt(variance / n));
    // The sample variance's standard error for a uniform: (b - a)^2 / sqrt(180 n).
    const double s = SampleStd(x);
    EXPECT_LT(std::abs(s * s - variance), 4.0 * (b - a) * (b - a) / std::sqrt(180.0 * n));
  }
  // The largest u rounds to hi in lo + (hi - lo) u: it stays below.
  EXPECT_LT(Quantile(UniformDistribution{a, b}, UnitUniform(~std::uint64_t{0})), b);
  EXPECT_GE(Quantile(UniformDistribution{a, b}, UnitUniform(0)), a);
}

TEST(ParameterDraws, LogNormalMedianAndLogStdWithinSamplingError) {
  const double median = 0.186;
  const double sigma = 0.2;
  for (const SamplingMethod method : {SamplingMethod::kRandom, SamplingMethod::kLatinHypercube}) {
    const auto x = Draw(LogNormalDistribution{median, sigma}, method);
    const double n = static_cast<double>(x.size());
    std::vector<double> log_x;
    for (const double v : x) {
      ASSERT_GT(v, 0.0);
      log_x.push_back(std::log(v));
    }
    // The sample median's standard error: sqrt(pi / 2) sigma / sqrt(n) on the log scale.
    EXPECT_LT(std::abs(std::log(Median(x)) - std::log(median)),
              4.0 * std::sqrt(std::acos(-1.0) / 2.0) * sigma / std::sqrt(n));
    EXPECT_NEAR(SampleStd(log_x) / sigma, 1.0, 0.04);
  }
  EXPECT_DOUBLE_EQ(Quantile(LogNormalDistribution{median, sigma}, 0.5), median);
}

TEST(ParameterDraws, LatinHypercubePutsOneDrawOfEachKeyInEachStratum) {
  for (const std::size_t count :
       {std::size_t{1}, std::size_t{7}, std::size_t{500}, std::size_t{100000}}) {
    SCOPED_TRACE(count);
    const auto u = UnitSamples({"a.x", "b.y", "c.z"}, count, 5, SamplingMethod::kLatinHypercube);
    const double n = static_cast<double>(count);
    for (std::size_t k = 0; k < 3; ++k) {
      std::vector<int> per_stratum(count, 0);
      for (std::size_t i = 0; i < count; ++i) {
        const double v = u[i][k];
        ASSERT_GT(v, 0.0);
        ASSERT_LT(v, 1.0);
        auto j = static_cast<std::size_t>(v * n);
        // The stratum by the same divisions as the sampler, whatever v * n rounds to.
        if (j >= count || v < static_cast<double>(j) / n) --j;
        if (v >= static_cast<double>(j + 1) / n) ++j;
        ASSERT_LT(j, count);
        ASSERT_GE(v, static_cast<double>(j) / n);
        ASSERT_LT(v, static_cast<double>(j + 1) / n);
        ++per_stratum[j];
      }
      EXPECT_TRUE(std::all_of(per_stratum.begin(), per_stratum.end(), [](int c) { return c == 1; }))
          << "key " << k;
    }
  }
}

}  // namespace
}  // namespace curesim::config
