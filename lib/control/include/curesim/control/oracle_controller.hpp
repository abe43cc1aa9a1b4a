#pragma once
// `controller.type: oracle`: the best scan with full knowledge (docs/oracle.md). At its first
// step, before the plant has moved, it computes the whole power and velocity schedule on the
// truth (PlanOracleSchedule: the true kernel, kinetics with bleaching and absorption), then plays
// it open loop; after the schedule the power is off and the source moves on to x_end.
//
// It is not a controller a line could run: it is built from the truth scenario, not the model
// (runner::RunScenario wires it so), and it ignores the estimate. It is the bound every other
// controller is measured against.
//
// Its report: at step 0 the optimisation's outcome (status: 1 converged, 2 max evaluations,
// 5 round-off limited or failed; iterations: SLSQP's cost evaluations over every K tried; cost:
// J + time_weight * process time), so that the solve time of step 0 is the oracle's compute
// time; at later steps status 0 (no solve). The schedule played is never worse than its start.

#include <cstdint>
#include <memory>

#include "curesim/config/scenario.hpp"
#include "curesim/control/control_step.hpp"
#include "curesim/control/oracle_schedule.hpp"
#include "curesim/signals/estimate.hpp"

namespace curesim::control {

struct OracleState {
  std::shared_ptr<const OraclePlan> plan;  // empty until the first step
  std::int64_t step = 0;
};

class OracleController {
 public:
  // `truth`: the scenario itself, not config::BeliefOf.
  explicit OracleController(const config::Scenario& truth);

  OracleState Initial() const { return {}; }
  ControlStep<OracleState> Compute(const OracleState& state, const signals::Estimate& estimate,
                                   const signals::ControlContext& context) const;

 private:
  config::Scenario truth_;
};

}  // namespace curesim::control
