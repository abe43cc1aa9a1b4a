#pragma once
// `estimator.type: perfect`: passes the plant truth (monomer, absorption, thermal gain) to the
// controller, with zero standard deviations. It isolates the controller from estimation error. The
// loop wires it to the plant's state instead of the camera (loop/blocks.hpp, TruthEstimator).

#include <Eigen/Dense>

#include "curesim/plant/curing_plant.hpp"
#include "curesim/signals/estimate.hpp"

namespace curesim::estimation {

class PerfectEstimator {
 public:
  PerfectEstimator(Eigen::VectorXd true_absorption, double true_thermal_gain)
      : true_absorption_(std::move(true_absorption)), true_thermal_gain_(true_thermal_gain) {}

  signals::Estimate FromTruth(const plant::PlantState& truth) const;

 private:
  Eigen::VectorXd true_absorption_;
  double true_thermal_gain_;
};

}  // namespace curesim::estimation
