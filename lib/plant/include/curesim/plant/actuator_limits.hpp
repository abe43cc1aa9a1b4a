#pragma once
// The physical limits of the robot and lamp (model.md section 2), applied to every command before
// it reaches the plant: 0 <= phi <= phi_max; |phi - phi_prev| <= slew * phi_max per control step;
// v_min <= v <= v_max; the source never passes x_end (v <= (x_end - x_a) / control_dt).

#include "curesim/config/scenario.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "curesim/plant/physics.hpp"

namespace curesim::plant {

class ActuatorLimits {
 public:
  explicit ActuatorLimits(const config::Scenario& scenario);

  signals::ActuatorInput Saturate(const signals::ActuatorInput& command,
                                  const signals::ActuatorInput& previous,
                                  double source_position_m) const;

  // The run is over: source at x_end with its power off.
  bool Finished(const signals::ActuatorInput& applied, double source_position_m) const;

 private:
  double power_max_;
  double power_step_max_;
  double velocity_min_;
  double velocity_max_;
  double x_end_;
  double control_dt_;
};

}  // namespace curesim::plant
