// The oracle's forward model and its adjoint (see the header).
#include "curesim/control/schedule_cure_model.hpp"

#include <cmath>

#include "curesim/plant/grid.hpp"
#include "curesim/plant/physics.hpp"

namespace curesim::control {
namespace {

// Per cell and powered substep: m after it, I_p, E, F(y), exp(kappa E).
constexpr std::size_t kStoredPerCell = 5;

}  // namespace

signals::ActuatorInput ScheduleCommand(const ScanSchedule& schedule, std::int64_t step,
                                       double position_m, double x_end_m, double velocity_max_mps) {
  if (step < schedule.steps()) {
    return {schedule.power_w[step], schedule.velocity_mps[step]};
  }
  const bool at_end = position_m >= x_end_m - plant::kArrivalTolerance_m;
  return {0.0, at_end ? 0.0 : velocity_max_mps};
}

ScheduleCureModel::ScheduleCureModel(const config::Scenario& s)
    : x_(plant::CellCentres(s.target.length, s.target.cells)),
      eta_(plant::EvaluateProfile(s.target.absorption, x_)),
      distance_(s.source.distance),
      photon_energy_(plant::PhotonEnergyPerMole(s.source.wavelength)),
      kappa_(plant::KineticFactor(s.material)),
      bleach_rate_(plant::BleachRate(s.material)),
      x_start_(s.actuator.x_start),
      x_end_(s.actuator.x_end),
      control_dt_(s.time.control_dt),
      substeps_(config::PlantSubsteps(s)),
      last_step_(config::LastControlStep(s)),
      power_max_(s.source.power_max),
      power_slew_w_(s.actuator.power_slew_max * s.source.power_max),
      velocity_min_(s.actuator.velocity_min),
      velocity_max_(s.actuator.velocity_max),
      setpoint_(s.setpoint.cure),
      path_(s),
      limits_(s) {
  // As the closed loop divides the control step.
  plant_dt_ = control_dt_ / static_cast<double>(substeps_);
  for (Eigen::Index j = 0; j < x_.size(); ++j) {
    if (x_[j] >= x_start_ && x_[j] <= x_end_) in_range_.push_back(j);
  }
}

double ScheduleCureModel::DeviationOf(const Eigen::VectorXd& monomer,
                                      Eigen::VectorXd* d_monomer) const {
  if (in_range_.empty()) return 0.0;
  const double n = static_cast<double>(in_range_.size());
  double sum = 0.0;
  if (d_monomer != nullptr) d_monomer->setZero(monomer.size());
  for (const Eigen::Index j : in_range_) {
    const double dev = 1.0 - monomer[j] - setpoint_;
    sum += dev * dev;
    if (d_monomer != nullptr) (*d_monomer)[j] = -2.0 * dev / n;
  }
  return sum / n;
}

double ScheduleCureModel::MeanCure(const Eigen::VectorXd& cure) const {
  if (in_range_.empty()) return 0.0;
  double sum = 0.0;
  for (const Eigen::Index j : in_range_) sum += cure[j];
  return sum / static_cast<double>(in_range_.size());
}

PlayedScan ScheduleCureModel::Run(const CommandSource& commands, Trajectory* trajectory) const {
  const Eigen::Index n = x_.size();
  Eigen::VectorXd monomer = Eigen::VectorXd::Ones(n);
  Eigen::VectorXd dose = Eigen::VectorXd::Zero(n);
  double position = path_.StartX();
  plant::PathProgress progress = path_.Start();  // a strip's single pass: it never turns
  signals::ActuatorInput applied;                // at rest, power off
  PlayedScan out;
  for (std::int64_t k = 0;; ++k) {
    const signals::ActuatorInput command =
        limits_.Saturate(commands(k, position, applied), applied, position, progress);
    out.finished = limits_.Finished(command, position, progress);
    if (out.finished || k >= last_step_) {
      out.end_step = k;
      break;
    }
    out.applied.push_back(command);
    for (std::int64_t s = 0; s < substeps_; ++s) {
      const plant::PathPoint mid =
          path_.Midway(position, progress, command.velocity_mps, command.power_w, plant_dt_);
      Eigen::VectorXd flux;
      double* stored = nullptr;  // this substep's row of the trajectory
      if (trajectory != nullptr) {
        trajectory->control_step.push_back(k);
        trajectory->mid.push_back(mid.x_m);
        trajectory->power.push_back(command.power_w);
        const std::size_t row = trajectory->cells.size();
        trajectory->cells.resize(row + kStoredPerCell * static_cast<std::size_t>(n));
        stored = trajectory->cells.data() + row;
      }
      if (command.power_w > 0.0) {
        flux = plant::PhotonFlux(eta_, x_, mid.x_m, command.power_w, distance_, photon_energy_);
        for (Eigen::Index j = 0; j < n; ++j) {
          const plant::CellCure cure =
              plant::CureOverStep(monomer[j], dose[j], flux[j], kappa_, bleach_rate_, plant_dt_);
          monomer[j] = cure.monomer;
          dose[j] = cure.dose;
          if (stored != nullptr) {
            double* c = stored + kStoredPerCell * j;
            c[0] = cure.monomer;
            c[1] = flux[j];
            c[2] = cure.exposure.exposure;
            c[3] = cure.exposure.bleach_factor;
            c[4] = cure.growth;
          }
        }
      }
      out.energy_j += command.power_w * plant_dt_;
      path_.Advance(position, progress, command.velocity_mps, command.power_w, plant_dt_);
    }
    applied = command;
  }
  out.position_m = position;
  out.deviation = DeviationOf(monomer, nullptr);
  out.cure = (1.0 - monomer.array()).matrix();
  out.monomer = std::move(monomer);
  return out;
}

PlayedScan ScheduleCureModel::Play(const CommandSource& commands) const {
  return Run(commands, nullptr);
}

PlayedScan ScheduleCureModel::Play(const ScanSchedule& schedule) const {
  return Run(
      [&](std::int64_t k, double position, const signals::ActuatorInput&) {
        return ScheduleCommand(schedule, k, position, x_end_, velocity_max_);
      },
      nullptr);
}

double ScheduleCureModel::Deviation(const ScanSchedule& schedule, ScanSchedule* gradient,
                                    Trajectory* workspace) const {
  const CommandSource commands = [&](std::int64_t k, double position,
                                     const signals::ActuatorInput&) {
    return ScheduleCommand(schedule, k, position, x_end_, velocity_max_);
  };
  if (gradient == nullptr) return Run(commands, nullptr).deviation;

  Trajectory local;
  Trajectory& t = workspace != nullptr ? *workspace : local;
  t.control_step.clear();
  t.mid.clear();
  t.power.clear();
  t.cells.clear();
  const PlayedScan played = Run(commands, &t);
  const Eigen::Index n = x_.size();
  const std::int64_t steps = schedule.steps();
  gradient->power_w = Eigen::VectorXd::Zero(steps);
  gradient->velocity_mps = Eigen::VectorXd::Zero(steps);

  Eigen::VectorXd lambda_m;
  DeviationOf(played.monomer, &lambda_m);
  Eigen::VectorXd lambda_d = Eigen::VectorXd::Zero(n);
  double lambda_p = 0.0;  // dJ/dp after the current substep
  const double h = plant_dt_;
  const double d2 = distance_ * distance_;
  const double a = bleach_rate_;

  // Walk the substeps backwards; one with the power off moves the source only.
  for (std::size_t s = t.mid.size(); s-- > 0;) {
    const std::int64_t k = t.control_step[s];
    double d_phi = 0.0, lambda_mid = 0.0;
    if (t.power[s] > 0.0) {
      const double mid = t.mid[s];
      const double* stored = t.cells.data() + s * kStoredPerCell * static_cast<std::size_t>(n);
      for (Eigen::Index j = 0; j < n; ++j) {
        const double* c = stored + kStoredPerCell * j;
        const double m_after = c[0], ip = c[1], e = c[2], f = c[3], growth = c[4];
        const double lambda_e = lambda_m[j] * m_after * kappa_;
        lambda_m[j] *= growth;
        const double y = a * ip * h;
        const double de_dip = (e / f) / ip * ((1.0 - y * f) - 0.5 * f);
        const double lambda_ip = lambda_e * de_dip + lambda_d[j] * h;
        lambda_d[j] -= a * e * lambda_e;
        d_phi += lambda_ip * ip;
        const double r = x_[j] - mid;
        lambda_mid += lambda_ip * ip * (4.0 * r / (r * r + d2));
      }
    }
    if (k < steps) {
      if (t.power[s] > 0.0) gradient->power_w[k] += d_phi / t.power[s];
      gradient->velocity_mps[k] += lambda_p * h + 0.5 * h * lambda_mid;
    }
    lambda_p += lambda_mid;
  }
  return played.deviation;
}

}  // namespace curesim::control
