#pragma once
// Standard normal draws that are identical on every platform for the same seed: a 64-bit
// Mersenne Twister (fully specified by the standard) feeding our own Box-Muller transform
// (std::normal_distribution is implementation-defined, so it is not used).

#include <cstdint>
#include <random>

namespace curesim::common {

class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed) : engine_(seed) {}

  // One N(0, 1) draw.
  double Next();

 private:
  double Uniform();  // in (0, 1), 53 bits
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace curesim::common
