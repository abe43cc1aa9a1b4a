#pragma once
// The two blocks the closed loop plugs in besides the plant: an estimator (Update) and a controller
// (Compute). Both are immutable after construction; what changes from step to step is a plain value
// struct that goes in and comes out.

#include <Eigen/Dense>
#include <limits>
#include <string>

#include "curesim/plant/curing_plant.hpp"

namespace curesim::sim {

// What the controller may know of the process: the estimator's output.
struct Estimate {
  Eigen::VectorXd monomer;         // M / M_init per cell
  Eigen::VectorXd absorption;      // eta per cell
  Eigen::VectorXd monomer_std;     // standard deviation of monomer (0 for the perfect estimator)
  Eigen::VectorXd absorption_std;  // standard deviation of eta
};

// One camera frame and what is known of the actuator when it was taken.
struct Measurement {
  double time_s = 0.0;
  double source_position_m = 0.0;
  plant::ActuatorInput last_input;  // input applied over the interval that just ended
  Eigen::VectorXd temperature;      // K per cell
  // The plant's true state and absorption, for the `perfect` estimator and for nothing else:
  // a real estimator works from `temperature` alone.
  const plant::PlantState* truth = nullptr;
  const Eigen::VectorXd* true_absorption = nullptr;
};

// Estimator state: the estimate plus whatever the filter carries (covariances, sensitivities).
struct EstimatorState {
  Estimate estimate;
  Eigen::VectorXd filter_state;
  Eigen::MatrixXd covariance;
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  virtual EstimatorState Initial(const Measurement& first_frame) const = 0;
  virtual EstimatorState Update(const EstimatorState& state, const Measurement& frame) const = 0;
};

// Outcome of one controller step: data, recorded per step, never an exception.
struct SolveReport {
  int status = 0;        // 0 ok / not applicable; solver-specific codes otherwise
  int iterations = 0;
  double cost = std::numeric_limits<double>::quiet_NaN();
  bool fallback = false; // the safe input was held because the solve failed
};

struct ControllerState {
  plant::ActuatorInput previous_input;  // as applied (after the actuator limits); set by the loop
  Eigen::VectorXd warm_start;  // shifted previous solution, empty at first
  // A model-based controller's own memory (the MPC's; empty for the others): the photon dose of
  // each cell integrated from the applied inputs and the absorption estimate [einstein/m^2], and
  // the last whole-scan plan (warm start of the next fit).
  Eigen::VectorXd dose;
  Eigen::VectorXd plan;
};

struct ControlContext {
  double time_s = 0.0;
  double source_position_m = 0.0;
};

struct ControllerStep {
  plant::ActuatorInput input;
  ControllerState state;
  SolveReport report;
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual ControllerState Initial() const = 0;
  virtual ControllerStep Compute(const ControllerState& state, const Estimate& estimate,
                                 const ControlContext& context) const = 0;
};

}  // namespace curesim::sim
