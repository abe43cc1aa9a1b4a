// The perfect estimator: truth in, estimate out.
#include "curesim/estimation/perfect_estimator.hpp"

#include <stdexcept>

namespace curesim::estimation {
namespace {

sim::EstimatorState FromTruth(const sim::Measurement& frame) {
  if (frame.truth == nullptr || frame.true_absorption == nullptr) {
    throw std::logic_error("perfect estimator: the loop passed no plant truth");
  }
  sim::EstimatorState state;
  state.estimate.monomer = frame.truth->monomer;
  state.estimate.absorption = *frame.true_absorption;
  state.estimate.monomer_std = Eigen::VectorXd::Zero(frame.truth->monomer.size());
  state.estimate.absorption_std = Eigen::VectorXd::Zero(frame.truth->monomer.size());
  return state;
}

}  // namespace

sim::EstimatorState PerfectEstimator::Initial(const sim::Measurement& first_frame) const {
  return FromTruth(first_frame);
}

sim::EstimatorState PerfectEstimator::Update(const sim::EstimatorState&,
                                             const sim::Measurement& frame) const {
  return FromTruth(frame);
}

}  // namespace curesim::estimation
