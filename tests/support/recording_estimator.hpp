#pragma once
// A test double around an estimator: delegates, and keeps every EstimatorState it returned, so
// that tests can inspect what the loop does not record (covariances, sensitivities).
#include <vector>

#include "curesim/sim/blocks.hpp"

namespace curesim::testing {

class RecordingEstimator : public sim::Estimator {
 public:
  explicit RecordingEstimator(const sim::Estimator& inner) : inner_(inner) {}

  sim::EstimatorState Initial(const sim::Measurement& first_frame) const override {
    states_.push_back(inner_.Initial(first_frame));
    return states_.back();
  }
  sim::EstimatorState Update(const sim::EstimatorState& state,
                             const sim::Measurement& frame) const override {
    states_.push_back(inner_.Update(state, frame));
    return states_.back();
  }

  const std::vector<sim::EstimatorState>& states() const { return states_; }

 private:
  const sim::Estimator& inner_;
  mutable std::vector<sim::EstimatorState> states_;  // a recorder: the estimate is unaffected
};

}  // namespace curesim::testing
