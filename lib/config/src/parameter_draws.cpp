// Parameter draws (parameter_draws.hpp): splitmix64 counter streams, Acklam's inverse normal CDF
// with a Halley step, the three distributions and the sample matrix.
#include "curesim/config/parameter_draws.hpp"

#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

namespace curesim::config {

namespace {

constexpr std::uint64_t kGamma = 0x9e3779b97f4a7c15ULL;
constexpr std::uint64_t kUniformStream = 0;
constexpr std::uint64_t kPermutationStream = 1;

// Acklam's coefficients (P. J. Acklam, "An algorithm for computing the inverse normal cumulative
// distribution function", 2003): a, b for the central region, c, d for the tails.
constexpr double kA[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                         1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
constexpr double kB[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                         6.680131188771972e+01, -1.328068155288572e+01};
constexpr double kC[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                         -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
constexpr double kD[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                         3.754408661907416e+00};
constexpr double kTailStart = 0.02425;  // below: the tail approximation

constexpr double kSqrtTwoPi = 2.50662827463100050242;
constexpr double kSqrtHalf = 0.70710678118654752440;

// Acklam's approximation of Phi^-1(p) for p in (0, 1/2].
double AcklamLowerHalf(double p) {
  if (p < kTailStart) {
    const double q = std::sqrt(-2.0 * std::log(p));
    return (((((kC[0] * q + kC[1]) * q + kC[2]) * q + kC[3]) * q + kC[4]) * q + kC[5]) /
           ((((kD[0] * q + kD[1]) * q + kD[2]) * q + kD[3]) * q + 1.0);
  }
  const double q = p - 0.5;
  const double r = q * q;
  return (((((kA[0] * r + kA[1]) * r + kA[2]) * r + kA[3]) * r + kA[4]) * r + kA[5]) * q /
         (((((kB[0] * r + kB[1]) * r + kB[2]) * r + kB[3]) * r + kB[4]) * r + 1.0);
}

// An integer uniform in 0..range-1 from the stream at `base`, by rejection of the 2^64 mod range
// lowest words (so no value is favoured); `n` is the stream's next index.
std::uint64_t UniformBelow(std::uint64_t base, std::uint64_t range, std::uint64_t& n) {
  const std::uint64_t rejected = (0 - range) % range;  // 2^64 mod range
  for (;;) {
    const std::uint64_t bits = StreamBits(base, n++);
    if (bits >= rejected) return bits % range;
  }
}

}  // namespace

std::uint64_t MixBits(std::uint64_t x) {
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t KeyHash(std::string_view key) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const char c : key) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

std::uint64_t StreamBase(std::uint64_t seed, std::string_view key, std::uint64_t stream) {
  return MixBits(MixBits(MixBits(seed) ^ KeyHash(key)) ^ stream);
}

std::uint64_t StreamBits(std::uint64_t base, std::uint64_t n) {
  return MixBits(base + (n + 1) * kGamma);
}

double UnitUniform(std::uint64_t bits) {
  constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
  return (static_cast<double>(bits >> 11) + 0.5) * kTwoToMinus53;
}

double InverseNormalCdf(double p) {
  if (!(p >= 0.0 && p <= 1.0)) return std::numeric_limits<double>::quiet_NaN();
  if (p == 0.0) return -std::numeric_limits<double>::infinity();
  if (p == 1.0) return std::numeric_limits<double>::infinity();
  // 1 - p is exact for p in [1/2, 1] (Sterbenz), so the upper half is the mirror of the lower.
  const bool upper = p > 0.5;
  const double q = upper ? 1.0 - p : p;
  double x = AcklamLowerHalf(q);
  // Halley's step on f(x) = Phi(x) - q: x - e / (1 + x e / 2) with e = f / Phi'(x). Skipped where
  // exp(x^2 / 2) would overflow (q below ~1e-308), where Acklam's 1.15e-9 stands.
  if (x * x < 1400.0) {
    const double e = 0.5 * std::erfc(-x * kSqrtHalf) - q;
    const double u = e * kSqrtTwoPi * std::exp(0.5 * x * x);
    x = x - u / (1.0 + 0.5 * x * u);
  }
  return upper ? -x : x;
}

double Quantile(const Distribution& distribution, double u) {
  struct Visitor {
    double u;
    double operator()(const NormalDistribution& d) const {
      return std::fma(d.std, InverseNormalCdf(u), d.mean);
    }
    double operator()(const UniformDistribution& d) const {
      const double x = std::fma(d.hi - d.lo, u, d.lo);
      // Rounding can reach hi when u is within an ulp of 1: the interval is half-open.
      return x < d.hi ? x : std::nextafter(d.hi, d.lo);
    }
    double operator()(const LogNormalDistribution& d) const {
      return std::exp(std::fma(d.sigma, InverseNormalCdf(u), std::log(d.median)));
    }
  };
  return std::visit(Visitor{u}, distribution);
}

std::vector<std::size_t> StratumPermutation(std::uint64_t seed, std::string_view key,
                                            std::size_t count) {
  std::vector<std::size_t> permutation(count);
  std::iota(permutation.begin(), permutation.end(), std::size_t{0});
  const std::uint64_t base = StreamBase(seed, key, kPermutationStream);
  std::uint64_t n = 0;
  for (std::size_t i = count; i-- > 1;) {
    const auto j = static_cast<std::size_t>(UniformBelow(base, i + 1, n));
    std::swap(permutation[i], permutation[j]);
  }
  return permutation;
}

std::vector<std::vector<double>> UnitSamples(const std::vector<std::string>& keys,
                                             std::size_t count, std::uint64_t seed,
                                             SamplingMethod method) {
  std::vector<std::vector<double>> u(count, std::vector<double>(keys.size()));
  const auto n = static_cast<double>(count);
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const std::uint64_t base = StreamBase(seed, keys[k], kUniformStream);
    std::vector<std::size_t> stratum;
    if (method == SamplingMethod::kLatinHypercube) {
      stratum = StratumPermutation(seed, keys[k], count);
    }
    for (std::size_t i = 0; i < count; ++i) {
      const double uniform = UnitUniform(StreamBits(base, i));
      if (method == SamplingMethod::kRandom) {
        u[i][k] = uniform;
        continue;
      }
      const auto s = static_cast<double>(stratum[i]);
      const double lower = s / n;
      const double upper = (s + 1.0) / n;
      const double value = (s + uniform) / n;  // rounds at most to an edge of the stratum
      u[i][k] = value < lower ? lower : value < upper ? value : std::nextafter(upper, 0.0);
    }
  }
  return u;
}

std::vector<std::vector<double>> DrawParameters(const std::vector<ParameterDraw>& draws,
                                                std::size_t count, std::uint64_t seed,
                                                SamplingMethod method) {
  std::vector<std::string> keys;
  keys.reserve(draws.size());
  for (const ParameterDraw& draw : draws) keys.push_back(draw.key);
  std::vector<std::vector<double>> x = UnitSamples(keys, count, seed, method);
  for (std::vector<double>& row : x) {
    for (std::size_t k = 0; k < draws.size(); ++k) row[k] = Quantile(draws[k].distribution, row[k]);
  }
  return x;
}

}  // namespace curesim::config
