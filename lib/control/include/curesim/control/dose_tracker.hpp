#pragma once
// The photon dose D_j [einstein/m^2] each cell has received, integrated by a controller from the
// inputs it applied and the estimated absorption: the bleaching state the estimate does not carry.
// Over the interval that just ended, at `substeps` mid points of the source's travel:
//   D_j += eta_j I(x_j; x_a(t_mid), phi) h / E_ph,   h = control_dt / substeps.
// On a panel the interval is the straight move from the source's previous point (x, y) to its
// current one (a control step of the raster path moves along a pass or across in a turn, never
// both), and I is the 2-D irradiance over the cells (x_j, y_i), row by row.

#include <Eigen/Dense>

#include "curesim/common/cpu_features.hpp"
#include "curesim/config/scenario.hpp"
#include "curesim/signals/actuator_input.hpp"

namespace curesim::control {

class DoseTracker {
 public:
  // The model's source and the scenario's grid and periods (PlantSubsteps mid points).
  explicit DoseTracker(const config::Scenario& scenario);

  // Adds the interval that ended with the source at `position_now` after `applied` was held; on
  // common::FastestSimdPath(), or on `path` (common/cpu_features.hpp): the same numbers either way.
  void Add(Eigen::VectorXd& dose, const signals::ActuatorInput& applied, double position_now,
           const Eigen::VectorXd& absorption) const;
  void Add(common::SimdPath path, Eigen::VectorXd& dose, const signals::ActuatorInput& applied,
           double position_now, const Eigen::VectorXd& absorption) const;
  // The panel's interval, from (x_from, y_from) to (x_to, y_to); fields over (y, x).
  void AddAlong(Eigen::VectorXd& dose, const signals::ActuatorInput& applied, double x_from,
                double y_from, double x_to, double y_to, const Eigen::VectorXd& absorption) const;

 private:
  Eigen::VectorXd x_;
  Eigen::VectorXd y_;
  double distance_;
  double photon_energy_;
  double control_dt_;
  int substeps_;
};

}  // namespace curesim::control
