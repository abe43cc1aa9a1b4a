#pragma once
// `controller.type: open_loop`: the way a line is run today, without feedback. The source scans at
// a constant velocity and power (or follows a piecewise-linear schedule in time) until it reaches
// the end of its pass (x_end on a strip), where its power goes off; on a raster path the turn
// follows and the next pass starts again at the scan's power. The actuator limits (power slew,
// velocity bounds) still apply.

#include "curesim/config/scenario.hpp"
#include "curesim/control/control_step.hpp"
#include "curesim/signals/estimate.hpp"

namespace curesim::control {

// The open loop keeps no memory between steps.
struct OpenLoopState {};

class OpenLoopController {
 public:
  explicit OpenLoopController(const config::Scenario& scenario);

  OpenLoopState Initial() const { return {}; }
  ControlStep<OpenLoopState> Compute(const OpenLoopState& state, const signals::Estimate& estimate,
                                     const signals::ControlContext& context) const;

 private:
  double velocity_;
  double power_;
  config::ScheduleConfig schedule_;
};

}  // namespace curesim::control
