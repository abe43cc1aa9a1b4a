#pragma once
// The photon dose D_j [einstein/m^2] each cell has received, integrated by a controller from the
// inputs it applied and the estimated absorption: the bleaching state the estimate does not carry.
// Over the interval that just ended, at `substeps` mid points of the source's travel:
//   D_j += eta_j I(x_j; x_a(t_mid), phi) h / E_ph,   h = control_dt / substeps.

#include <Eigen/Dense>

#include "curesim/config/scenario.hpp"
#include "curesim/signals/actuator_input.hpp"

namespace curesim::control {

class DoseTracker {
 public:
  // The model's source and the scenario's grid and periods (PlantSubsteps mid points).
  explicit DoseTracker(const config::Scenario& scenario);

  // Adds the interval that ended with the source at `position_now` after `applied` was held.
  void Add(Eigen::VectorXd& dose, const signals::ActuatorInput& applied, double position_now,
           const Eigen::VectorXd& absorption) const;

 private:
  Eigen::VectorXd x_;
  double distance_;
  double photon_energy_;
  double control_dt_;
  int substeps_;
};

}  // namespace curesim::control
