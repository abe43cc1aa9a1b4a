#pragma once
// A test double around a camera-frame filter: delegates, and keeps every state it returned, so
// that tests can inspect what the loop does not record (covariances, sensitivities). It has the
// filter's shape, so the loop takes it as loop::FrameEstimator<RecordingFilter<Filter>>.
#include <vector>

#include "curesim/loop/blocks.hpp"

namespace curesim::testing {

template <class Filter>
class RecordingFilter {
 public:
  using State = typename loop::FrameEstimator<Filter>::State;

  explicit RecordingFilter(const Filter& inner) : inner_(inner) {}

  State Initial(const signals::Measurement& first_frame) const {
    states_.push_back(inner_.Initial(first_frame));
    return states_.back();
  }
  State Update(const State& state, const signals::Measurement& frame) const {
    states_.push_back(inner_.Update(state, frame));
    return states_.back();
  }

  const std::vector<State>& states() const { return states_; }

 private:
  const Filter& inner_;
  mutable std::vector<State> states_;  // a recorder: the estimate is unaffected
};

}  // namespace curesim::testing
