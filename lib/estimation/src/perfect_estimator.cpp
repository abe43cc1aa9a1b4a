// The perfect estimator: truth in, estimate out.
#include "curesim/estimation/perfect_estimator.hpp"

namespace curesim::estimation {

signals::Estimate PerfectEstimator::FromTruth(const plant::PlantState& truth) const {
  const Eigen::Index n = truth.monomer.size();
  return {truth.monomer,
          true_absorption_,
          Eigen::VectorXd::Zero(n),
          Eigen::VectorXd::Zero(n),
          true_thermal_gain_,
          0.0};
}

}  // namespace curesim::estimation
