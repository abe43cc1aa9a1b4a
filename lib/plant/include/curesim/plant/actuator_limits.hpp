#pragma once
// The physical limits of the robot and lamp (model.md section 2), applied to every command before
// it reaches the plant: 0 <= phi <= phi_max; |phi - phi_prev| <= slew * phi_max per control step;
// v_min <= v <= v_max; the source never passes the end of its pass (v <= what is left of the pass
// / control_dt; x_end on a strip). In a turn of the raster path (raster_path.hpp) the path sets
// the input: the turn speed (never past the next pass) and the turn power, slew-limited.

#include "curesim/config/scenario.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "curesim/plant/physics.hpp"
#include "curesim/plant/raster_path.hpp"

namespace curesim::plant {

class ActuatorLimits {
 public:
  explicit ActuatorLimits(const config::Scenario& scenario);

  signals::ActuatorInput Saturate(const signals::ActuatorInput& command,
                                  const signals::ActuatorInput& previous, double source_position_m,
                                  const PathProgress& progress) const;

  // The run is over: source at the end of the last pass (x_end on a strip) with its power off.
  bool Finished(const signals::ActuatorInput& applied, double source_position_m,
                const PathProgress& progress) const;

 private:
  RasterPath path_;
  double power_max_;
  double power_step_max_;
  double velocity_min_;
  double velocity_max_;
  double control_dt_;
};

}  // namespace curesim::plant
