// IR camera frames: truth plus seeded white noise.
#include "curesim/plant/ir_camera.hpp"

namespace curesim::plant {

Eigen::VectorXd IrCamera::Measure(const PlantState& state, common::GaussianNoise& noise) const {
  Eigen::VectorXd frame = state.temperature;
  if (noise_std_k_ > 0.0) {
    for (Eigen::Index j = 0; j < frame.size(); ++j) frame[j] += noise_std_k_ * noise.Next();
  }
  return frame;
}

}  // namespace curesim::plant
