// Platform-independent normal draws (Box-Muller on a 64-bit Mersenne Twister).
#include "curesim/common/gaussian_noise.hpp"

#include <cmath>
#include <numbers>

namespace curesim::common {

double GaussianNoise::Uniform() {
  // 53 random bits, shifted off zero: u in (0, 1).
  return (static_cast<double>(engine_() >> 11) + 0.5) * 0x1.0p-53;
}

double GaussianNoise::Next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double radius = std::sqrt(-2.0 * std::log(Uniform()));
  const double angle = 2.0 * std::numbers::pi * Uniform();
  spare_ = radius * std::sin(angle);
  has_spare_ = true;
  return radius * std::cos(angle);
}

}  // namespace curesim::common
