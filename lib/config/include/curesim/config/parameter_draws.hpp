#pragma once
// Parameter draws for the `sample:` section of a sweep file (sweep_file.hpp): a portable
// counter-based generator, the inverse normal CDF, three distributions and the matrix of draws
// (sample i, key k). Nothing from <random>: its distributions are implementation-defined, so the
// same sweep file would draw other values with another standard library.
//
// Bits. splitmix64 (Steele, Lea and Flood, OOPSLA 2014) used counter-based: with mix() its output
// function, a bijection of 64-bit words, gamma = 0x9e3779b97f4a7c15 and h(key) the 64-bit FNV-1a
// hash of the key's bytes,
//   base(seed, key, stream) = mix(mix(mix(seed) ^ h(key)) ^ stream)
//   bits(base, n)           = mix(base + (n + 1) gamma)         (mod 2^64)
// the n-th output of splitmix64 started at `base`. Stream 0 gives the uniforms, stream 1 the Latin
// hypercube's permutations.
//
// Uniform in (0, 1) from the top 53 bits b of bits(): U = (b + 1/2) 2^-53, never 0 or 1.
//
// Unit samples u_ik in (0, 1), n = count:
//   random           u_ik = U_ik = U(bits(base(seed, key_k, 0), i))
//   latin_hypercube  u_ik = (pi_k(i) + U_ik) / n, kept inside [pi_k(i) / n, (pi_k(i) + 1) / n)
// where pi_k is a permutation of 0..n-1 by Fisher-Yates (i = n-1 down to 1 swaps i with a j
// uniform in 0..i, by rejection from bits(base(seed, key_k, 1), 0, 1, ...)). So each of the n
// strata [j/n, (j+1)/n) holds exactly one u_ik of each key.
//
// Distributions, x = Q(u), with Phi^-1 the inverse standard normal CDF:
//   normal {mean, std}          x = mean + std Phi^-1(u)
//   uniform [lo, hi]            x = lo + (hi - lo) u, in [lo, hi)
//   log_normal {median, sigma}  x = exp(ln(median) + sigma Phi^-1(u))   (sigma: std of ln x)
//
// What a draw depends on: u_ik on (seed, the key's name, i) for `random`, and on n too for
// `latin_hypercube`; never on the other keys, their order or their distributions. Adding, removing
// or reordering keys leaves every other key's draws unchanged, and so does changing one key's
// distribution (common random numbers: the same u_ik). With `random`, the first n draws of a
// larger count are the n draws of count n.
//
// Portability: the bits, U, u_ik and the uniform draws use integer arithmetic and correctly rounded
// IEEE operations only (the affine maps through std::fma, so that no compiler contracts them
// differently): they are bit-identical on every platform. Phi^-1 and exp() go through the C maths
// library (log, sqrt, exp, erfc), so normal and log-normal draws can differ in the last bits with
// another maths library (README, Reproducibility).

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace curesim::config {

// splitmix64's output function.
std::uint64_t MixBits(std::uint64_t x);

// The 64-bit FNV-1a hash of `key`'s bytes.
std::uint64_t KeyHash(std::string_view key);

// base() of the header: the start of the stream `stream` of `key` under `seed`.
std::uint64_t StreamBase(std::uint64_t seed, std::string_view key, std::uint64_t stream);

// bits() of the header: the `n`-th 64-bit word of the stream starting at `base`.
std::uint64_t StreamBits(std::uint64_t base, std::uint64_t n);

// U of the header: the top 53 bits of `bits` as a double in (0, 1).
double UnitUniform(std::uint64_t bits);

// Phi^-1(p): Acklam's rational approximation (relative error below 1.15e-9) refined by one step
// of Halley's method on Phi(x) - p, with Phi(x) = erfc(-x / sqrt 2) / 2, computed on the lower
// half (p > 1/2 as -Phi^-1(1 - p)), so the tails keep their relative accuracy. Absolute error
// below 1e-14 for p in [1e-300, 1 - 1e-16]. -inf at 0, +inf at 1, NaN outside [0, 1].
double InverseNormalCdf(double p);

struct NormalDistribution {
  double mean = 0.0;
  double std = 1.0;  // > 0
};

struct UniformDistribution {
  double lo = 0.0;
  double hi = 1.0;  // > lo, hi - lo finite
};

struct LogNormalDistribution {
  double median = 1.0;  // > 0
  double sigma = 1.0;   // > 0: the standard deviation of ln x
};

using Distribution = std::variant<NormalDistribution, UniformDistribution, LogNormalDistribution>;

// Q(u) of the header, for u in (0, 1).
double Quantile(const Distribution& distribution, double u);

enum class SamplingMethod { kRandom, kLatinHypercube };

// One parameter to draw: a key (which names the key's streams) and its distribution.
struct ParameterDraw {
  std::string key;
  Distribution distribution;
};

// The permutation pi of 0..count-1 of the Latin hypercube for `key`.
std::vector<std::size_t> StratumPermutation(std::uint64_t seed, std::string_view key,
                                            std::size_t count);

// u_ik of the header: `count` rows (samples) of one value per key, in the order of `keys`.
std::vector<std::vector<double>> UnitSamples(const std::vector<std::string>& keys,
                                             std::size_t count, std::uint64_t seed,
                                             SamplingMethod method);

// The draws x_ik = Q_k(u_ik): `count` rows of one value per draw, in the order of `draws`.
std::vector<std::vector<double>> DrawParameters(const std::vector<ParameterDraw>& draws,
                                                std::size_t count, std::uint64_t seed,
                                                SamplingMethod method);

}  // namespace curesim::config
