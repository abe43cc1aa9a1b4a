#pragma once
// `estimator.type: perfect`: passes the plant truth (monomer, absorption) to the controller, with
// zero standard deviations. It isolates the controller from estimation error.

#include "curesim/sim/blocks.hpp"

namespace curesim::estimation {

class PerfectEstimator : public sim::Estimator {
 public:
  sim::EstimatorState Initial(const sim::Measurement& first_frame) const override;
  sim::EstimatorState Update(const sim::EstimatorState& state,
                             const sim::Measurement& frame) const override;
};

}  // namespace curesim::estimation
