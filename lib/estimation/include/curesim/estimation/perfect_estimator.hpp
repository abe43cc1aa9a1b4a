#pragma once
// `estimator.type: perfect`: passes the plant truth (monomer, absorption) to the controller, with
// zero standard deviations. It isolates the controller from estimation error. The loop wires it to
// the plant's state instead of the camera (loop/blocks.hpp, TruthEstimator).

#include <Eigen/Dense>

#include "curesim/plant/curing_plant.hpp"
#include "curesim/signals/estimate.hpp"

namespace curesim::estimation {

class PerfectEstimator {
 public:
  explicit PerfectEstimator(Eigen::VectorXd true_absorption)
      : true_absorption_(std::move(true_absorption)) {}

  signals::Estimate FromTruth(const plant::PlantState& truth) const;

 private:
  Eigen::VectorXd true_absorption_;
};

}  // namespace curesim::estimation
