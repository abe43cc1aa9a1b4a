#pragma once
// The final cure a whole scan schedule gives on the truth, and its gradient by adjoint: the
// oracle's forward model (docs/oracle.md, section 2).
//
// The cure of cell j depends only on its own monomer m_j and dose D_j and on the source (model.md
// section 1: temperature does not enter the kinetics), so the model carries (m_j, D_j) and the
// source position p, and steps them exactly as the closed loop and CuringPlant::Step do: per
// control step k the command (phi_k, v_k) through ActuatorLimits::Saturate, the run's end by
// ActuatorLimits::Finished, then S = control_dt / plant_dt substeps of h = plant_dt with
//
//   mid  = p + v h / 2,   p' = p + v h              (RasterPath::Midway, Advance; a strip's pass)
//   I_pj = eta_j phi d0^2 / (pi ((x_j - mid)^2 + d0^2)^2) / E_ph          (PhotonFlux)
//   E_j  = sqrt(I_pj) exp(-a D_j) h F(a I_pj h),  F(y) = (1 - e^-y) / y  (ExposureOverStep)
//   m_j' = m_j exp(kappa E_j),   D_j' = D_j + I_pj h                      (CureOverStep)
//
// with the same functions, so that its final cure equals the run's /plant/cure to round-off (a
// test holds it to 1e-12). After the schedule's K steps the command is power off, moving on
// (at v_max) if x_end is not reached yet; the run ends at x_end with the power off, or at t_end.
//
// The cost is the mean squared final-cure deviation over the cells in [x_start, x_end],
//   J = (1/n) sum_j (1 - m_j - alpha*)^2,
// and its gradient w.r.t. every (phi_k, v_k), k < K, comes from one reverse pass over the stored
// trajectory: with lambda = dJ/d(state after a substep),
//   lambda_E   = lambda_m' m_j' kappa
//   lambda_m   = lambda_m' exp(kappa E_j)
//   dE/dI_p    = (E / F) / I_p (e^-y - F / 2),   e^-y = 1 - y F,   y = a I_p h
//   lambda_Ip  = lambda_E dE/dI_p + lambda_D' h
//   lambda_D   = lambda_D' - a E_j lambda_E
//   dJ/dphi_k += sum_j lambda_Ip I_pj / phi_k
//   lambda_mid = sum_j lambda_Ip I_pj (-4 (mid - x_j) / ((x_j - mid)^2 + d0^2))
//   dJ/dv_k   += lambda_p' h + lambda_mid h / 2,   lambda_p = lambda_p' + lambda_mid.
// It is the gradient of the map without the actuator's clamps (Saturate's slew, range and x_end
// rules), which equals the exact one wherever the schedule is strictly within the limits; the
// oracle's constraints keep its schedules there (up to round-off). dJ/dphi grows as phi^-1/2 near
// phi = 0 (sqrt of the flux), which is why the oracle keeps its power above a floor but at the end.

#include <Eigen/Dense>
#include <cstdint>
#include <functional>
#include <vector>

#include "curesim/config/scenario.hpp"
#include "curesim/plant/actuator_limits.hpp"
#include "curesim/plant/raster_path.hpp"
#include "curesim/signals/actuator_input.hpp"

namespace curesim::control {

// The commands of control steps 0..K-1 of a scan.
struct ScanSchedule {
  Eigen::VectorXd power_w;
  Eigen::VectorXd velocity_mps;
  std::int64_t steps() const { return power_w.size(); }
};

// What a schedule commands at control step `step`: its own entry for step < K, then power off,
// moving on at `velocity_max_mps` until the source is at `x_end_m` (the oracle plays the same).
signals::ActuatorInput ScheduleCommand(const ScanSchedule& schedule, std::int64_t step,
                                       double position_m, double x_end_m, double velocity_max_mps);

// The played scan: final state and what the run would record.
struct PlayedScan {
  Eigen::VectorXd monomer;    // final m_j
  Eigen::VectorXd cure;       // 1 - m_j
  double position_m = 0.0;    // final source position
  std::int64_t end_step = 0;  // the control step at which the run ends (records 0..end_step)
  bool finished = false;      // ended at x_end with the power off (else at t_end)
  double energy_j = 0.0;      // sum of phi h over the plant steps
  double deviation = 0.0;     // J, the mean squared deviation over [x_start, x_end]
  std::vector<signals::ActuatorInput> applied;  // per control step 0..end_step-1, after the limits
};

// A command per control step from the step index, the source position and the input applied over
// the previous step (what a controller is told).
using CommandSource = std::function<signals::ActuatorInput(std::int64_t step, double position_m,
                                                           const signals::ActuatorInput& previous)>;

class ScheduleCureModel {
 public:
  // The forward trajectory the reverse pass reads: per plant substep s the control step, mid
  // position and power, and per cell (with the power on) m after it, I_p, E, F(y) and
  // exp(kappa E). Pass one to Deviation to reuse its memory across calls.
  struct Trajectory {
    std::vector<std::int64_t> control_step;
    std::vector<double> mid, power;
    std::vector<double> cells;  // substep-major, then cell, then the five factors
  };

  explicit ScheduleCureModel(const config::Scenario& truth);

  // Plays `commands` from the run's start as the closed loop would.
  PlayedScan Play(const CommandSource& commands) const;
  PlayedScan Play(const ScanSchedule& schedule) const;

  // J of `schedule`; with `gradient`, dJ/dphi_k and dJ/dv_k for k < K (same sizes as the
  // schedule), the trajectory kept in `workspace` when given.
  double Deviation(const ScanSchedule& schedule, ScanSchedule* gradient,
                   Trajectory* workspace = nullptr) const;

  // The mean of `cure` over the cells in [x_start, x_end].
  double MeanCure(const Eigen::VectorXd& cure) const;

  double x_start() const { return x_start_; }
  double x_end() const { return x_end_; }
  double control_dt() const { return control_dt_; }
  std::int64_t last_step() const { return last_step_; }
  double power_max() const { return power_max_; }
  double power_slew_w() const { return power_slew_w_; }
  double velocity_min() const { return velocity_min_; }
  double velocity_max() const { return velocity_max_; }
  double setpoint() const { return setpoint_; }

 private:
  PlayedScan Run(const CommandSource& commands, Trajectory* trajectory) const;
  double DeviationOf(const Eigen::VectorXd& monomer, Eigen::VectorXd* d_monomer) const;

  Eigen::VectorXd x_;
  Eigen::VectorXd eta_;
  std::vector<Eigen::Index> in_range_;  // cells in [x_start, x_end]
  double distance_;
  double photon_energy_;
  double kappa_;
  double bleach_rate_;
  double x_start_, x_end_;
  double control_dt_, plant_dt_;
  std::int64_t substeps_;
  std::int64_t last_step_;
  double power_max_, power_slew_w_;
  double velocity_min_, velocity_max_;
  double setpoint_;
  plant::RasterPath path_;  // a strip's: one pass from x_start to x_end
  plant::ActuatorLimits limits_;
};

}  // namespace curesim::control
