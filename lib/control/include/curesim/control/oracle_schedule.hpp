#pragma once
// The oracle's schedule: the power and velocity of the whole scan that minimise the final-cure
// deviation on the truth, with a small weight on process time, within every actuator limit
// (docs/oracle.md, sections 3-5).
//
// Parameterisation. For K control steps (the run ends at step K), node values P_i, V_i at steps
// s_0 = 0, s_i = i n_s, ..., s_last = K - 1 (n_s = node_spacing / control_dt, rounded, >= 1),
// linear in between: phi_k = P_i + (P_(i+1) - P_i) (k - s_i) / (s_(i+1) - s_i), the same for v.
// Variables z = (P / phi_max, V / v_max).
//
// One optimisation, K fixed:   minimise J(z) = (1/n) sum_j (alpha_j - alpha*)^2
//   subject to  floor <= P_i / phi_max <= 1,   v_min <= V_i <= v_max            (bounds)
//               P_0 <= slew phi_max,  P_last <= slew phi_max       (phi_-1 = 0, phi_K = 0: off)
//               |P_(i+1) - P_i| <= (s_(i+1) - s_i) slew phi_max              (linear, slew)
//               sum_k v_k control_dt = x_end - x_start                      (linear, travel)
// so that every per-step phi_k and v_k is within the actuator's limits (linear interpolation
// keeps node bounds and turns node slopes into per-step increments). The power floor (kPowerFloor
// of phi_max) keeps dJ/dphi finite (it grows as phi^-1/2). J and dJ/dz by ScheduleCureModel
// (adjoint), chained through the interpolation: dJ/dP_i = sum_k w_ki dJ/dphi_k. NLopt's SLSQP,
// from a tuned constant scan: v = (x_end - x_start) / (K control_dt), and the power a bisection
// on the model sets to give the set point as mean cure, ramped up and down at the slew limit.
//
// Outer search: K over [ceil((x_end - x_start) / (v_max control_dt)), last step] (and at most
// (x_end - x_start) / (v_min control_dt)) by golden section on the integers, minimising
//   C(K) = J*(K) + time_weight K control_dt,
// (controller.oracle.process_time > 0 fixes K to it instead, clamped to that range), each J*(K)
// from a short optimisation (relative tolerance kSearchTolerance, at most
// kSearchEvaluations) on a coarse model (one plant step per control step); then the optimisation
// at the chosen K is continued from there on the exact model to controller.oracle.tolerance and
// .max_evaluations.
// Last, the scenario's open-loop scan (controller.velocity and .power, through the actuator's
// limits) is played on the same model; when its J is lower, it is kept: the oracle's deviation is
// never worse than that scan's.

#include <Eigen/Dense>
#include <cstdint>
#include <vector>

#include "curesim/config/scenario.hpp"
#include "curesim/control/schedule_cure_model.hpp"

namespace curesim::control {

// The power's lower bound at the nodes, as a fraction of phi_max.
inline constexpr double kPowerFloor = 1.0e-3;
// The search's optimisations, one per K tried.
inline constexpr double kSearchTolerance = 1.0e-4;
inline constexpr int kSearchEvaluations = 150;

// Linear interpolation from the nodes to every control step 0..K-1.
class ScheduleNodes {
 public:
  ScheduleNodes(std::int64_t steps, std::int64_t spacing_steps);

  Eigen::Index size() const { return static_cast<Eigen::Index>(node_steps_.size()); }
  std::int64_t steps() const { return steps_; }
  const std::vector<std::int64_t>& node_steps() const { return node_steps_; }
  // Per-step values from node values.
  Eigen::VectorXd Interpolate(const Eigen::VectorXd& nodes) const;
  // The transpose: node gradient from a per-step gradient.
  Eigen::VectorXd Gather(const Eigen::VectorXd& per_step) const;

 private:
  std::int64_t steps_;
  std::vector<std::int64_t> node_steps_;
};

// How an optimisation ended (own type; the NLopt codes stay in the .cpp).
enum class OracleStatus {
  kConverged,        // the cost or step tolerance was met
  kMaxEvaluations,   // controller.oracle.max_evaluations was reached
  kRoundoffLimited,  // SLSQP could not make progress in floating point (usually at the optimum)
  kFailed,           // any other failure; the start is kept
};
const char* ToString(OracleStatus status);

// One optimisation at K steps.
struct OracleOptimisation {
  std::int64_t steps = 0;  // K
  Eigen::VectorXd nodes;   // z at the end
  ScanSchedule start;      // the tuned constant scan it started from
  ScanSchedule schedule;   // the result (the start when that is better)
  double start_deviation = 0.0;
  double deviation = 0.0;  // J of `schedule`, played through the actuator's limits
  OracleStatus status = OracleStatus::kFailed;
  int evaluations = 0;
};

// The problem for one K: the model, the nodes and the bounds (exposed for the tests).
class OracleProblem {
 public:
  OracleProblem(const ScheduleCureModel& model, const config::OracleConfig& config,
                std::int64_t steps);

  const ScheduleNodes& nodes() const { return nodes_; }
  Eigen::Index num_variables() const { return 2 * nodes_.size(); }
  // The per-step schedule of z.
  ScanSchedule ScheduleOf(const Eigen::VectorXd& z) const;
  // J(z), and dJ/dz when `gradient` is given (the trajectory kept in `workspace` if given).
  double Cost(const Eigen::VectorXd& z, Eigen::VectorXd* gradient,
              ScheduleCureModel::Trajectory* workspace = nullptr) const;
  // The tuned constant scan as z.
  Eigen::VectorXd Start() const;
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  // Rows of A z <= b (slew) and of c' z = d (travel).
  const Eigen::MatrixXd& slew_rows() const { return slew_rows_; }
  const Eigen::VectorXd& slew_bounds() const { return slew_bounds_; }
  const Eigen::VectorXd& travel_row() const { return travel_row_; }
  double travel() const { return travel_; }

  // SLSQP from `start` (the tuned constant scan when empty) with the given tolerance and cap.
  OracleOptimisation Optimise() const;
  OracleOptimisation Optimise(const Eigen::VectorXd& start, double tolerance,
                              int max_evaluations) const;

 private:
  const ScheduleCureModel& model_;
  config::OracleConfig config_;
  ScheduleNodes nodes_;
  Eigen::VectorXd lower_, upper_;
  Eigen::MatrixXd slew_rows_;
  Eigen::VectorXd slew_bounds_;
  Eigen::VectorXd travel_row_;
  double travel_ = 0.0;
};

// The oracle's result.
struct OraclePlan {
  ScanSchedule schedule;
  OracleStatus status = OracleStatus::kFailed;  // of the optimisation at the chosen K
  std::int64_t steps = 0;                       // K
  double deviation = 0.0;                       // J played (mean squared deviation)
  double cost = 0.0;                            // J + time_weight * process time
  double open_loop_deviation = 0.0;             // J of the scenario's open-loop scan
  bool open_loop_kept = false;                  // that scan was better and is played
  int evaluations = 0;         // SLSQP's cost evaluations of the final optimisation
  int search_evaluations = 0;  // and of the search's, on the coarse model
  int optimisations = 0;       // numbers of steps K the search tried
};

// The whole search on the truth scenario `truth`.
OraclePlan PlanOracleSchedule(const config::Scenario& truth);

}  // namespace curesim::control
