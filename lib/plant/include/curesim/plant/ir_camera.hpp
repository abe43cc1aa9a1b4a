#pragma once
// The IR camera: the true temperature field plus white Gaussian noise of `noise_std` K per cell and
// frame, drawn from a seeded generator so that the same seed gives the same frames.

#include <Eigen/Dense>

#include "curesim/common/gaussian_noise.hpp"
#include "curesim/plant/curing_plant.hpp"

namespace curesim::plant {

class IrCamera {
 public:
  explicit IrCamera(double noise_std_k) : noise_std_k_(noise_std_k) {}

  Eigen::VectorXd Measure(const PlantState& state, common::GaussianNoise& noise) const;

 private:
  double noise_std_k_;
};

}  // namespace curesim::plant
