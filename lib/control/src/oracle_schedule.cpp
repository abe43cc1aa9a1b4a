// The oracle's optimisation (see the header). The only file of the oracle that sees NLopt.
#include "curesim/control/oracle_schedule.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>

#include "curesim/control/open_loop_controller.hpp"
#include "curesim/plant/raster_path.hpp"

namespace curesim::control {
namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

constexpr int kPowerBisections = 40;
// The slew limit the schedule is held to, as a share of the actuator's: the margin keeps the
// interpolation's round-off from tripping ActuatorLimits::Saturate (which would then leave a
// residue of power at the finishing step).
constexpr double kSlewMargin = 1.0 - 1.0e-9;

OracleStatus StatusOf(nlopt_result result) {
  switch (result) {
    case NLOPT_SUCCESS:
    case NLOPT_STOPVAL_REACHED:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED:
      return OracleStatus::kConverged;
    case NLOPT_MAXEVAL_REACHED:
    case NLOPT_MAXTIME_REACHED:
      return OracleStatus::kMaxEvaluations;
    case NLOPT_ROUNDOFF_LIMITED:
      return OracleStatus::kRoundoffLimited;
    default:
      return OracleStatus::kFailed;
  }
}

struct NloptDeleter {
  void operator()(nlopt_opt opt) const { nlopt_destroy(opt); }
};

struct Callback {
  const OracleProblem* problem;
  double scale;  // J of the start: the optimiser sees J / scale
  int evaluations = 0;
  ScheduleCureModel::Trajectory workspace;
};

double Objective(unsigned n, const double* x, double* grad, void* data) {
  auto& c = *static_cast<Callback*>(data);
  ++c.evaluations;
  const Eigen::Map<const Eigen::VectorXd> z(x, n);
  if (grad == nullptr) return c.problem->Cost(z, nullptr) / c.scale;
  Eigen::VectorXd g;
  const double cost = c.problem->Cost(z, &g, &c.workspace);
  Eigen::Map<Eigen::VectorXd>(grad, n) = g / c.scale;
  return cost / c.scale;
}

void SlewRows(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  const auto& p = *static_cast<const OracleProblem*>(data);
  const Eigen::Map<const Eigen::VectorXd> z(x, n);
  Eigen::Map<Eigen::VectorXd>(result, m) = p.slew_rows() * z - p.slew_bounds();
  if (grad != nullptr) Eigen::Map<RowMajorMatrix>(grad, m, n) = p.slew_rows();
}

double Travel(unsigned n, const double* x, double* grad, void* data) {
  const auto& p = *static_cast<const OracleProblem*>(data);
  const Eigen::Map<const Eigen::VectorXd> z(x, n);
  if (grad != nullptr) Eigen::Map<Eigen::VectorXd>(grad, n) = p.travel_row();
  return p.travel_row().dot(z) - p.travel();
}

}  // namespace

const char* ToString(OracleStatus status) {
  switch (status) {
    case OracleStatus::kConverged:
      return "converged";
    case OracleStatus::kMaxEvaluations:
      return "max evaluations";
    case OracleStatus::kRoundoffLimited:
      return "round-off limited";
    case OracleStatus::kFailed:
      return "failed";
  }
  return "unknown";
}

ScheduleNodes::ScheduleNodes(std::int64_t steps, std::int64_t spacing_steps) : steps_(steps) {
  if (steps < 1 || spacing_steps < 1) throw std::invalid_argument("ScheduleNodes: empty grid");
  for (std::int64_t s = 0; s < steps - 1; s += spacing_steps) node_steps_.push_back(s);
  node_steps_.push_back(steps - 1);
  if (node_steps_.size() >= 2 && node_steps_[node_steps_.size() - 2] == steps - 1) {
    node_steps_.pop_back();
  }
}

Eigen::VectorXd ScheduleNodes::Interpolate(const Eigen::VectorXd& nodes) const {
  Eigen::VectorXd out(steps_);
  if (size() == 1) return out.setConstant(nodes[0]);
  for (Eigen::Index i = 0; i + 1 < size(); ++i) {
    const std::int64_t a = node_steps_[i], b = node_steps_[i + 1];
    for (std::int64_t k = a; k <= b; ++k) {
      const double w = static_cast<double>(k - a) / static_cast<double>(b - a);
      out[k] = (1.0 - w) * nodes[i] + w * nodes[i + 1];  // exactly the node's value at a node
    }
  }
  return out;
}

Eigen::VectorXd ScheduleNodes::Gather(const Eigen::VectorXd& per_step) const {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(size());
  if (size() == 1) {
    out[0] = per_step.sum();
    return out;
  }
  for (Eigen::Index i = 0; i + 1 < size(); ++i) {
    const std::int64_t a = node_steps_[i], b = node_steps_[i + 1];
    // Step b belongs to the next segment, except the very last step.
    const std::int64_t last = i + 2 == size() ? b : b - 1;
    for (std::int64_t k = a; k <= last; ++k) {
      const double w = static_cast<double>(k - a) / static_cast<double>(b - a);
      out[i] += (1.0 - w) * per_step[k];
      out[i + 1] += w * per_step[k];
    }
  }
  return out;
}

OracleProblem::OracleProblem(const ScheduleCureModel& model, const config::OracleConfig& config,
                             std::int64_t steps)
    : model_(model),
      config_(config),
      nodes_(steps,
             std::max<std::int64_t>(1, std::llround(config.node_spacing / model.control_dt()))) {
  const Eigen::Index n = nodes_.size();
  const double slew = kSlewMargin * model.power_slew_w() / model.power_max();
  lower_.resize(2 * n);
  upper_.resize(2 * n);
  lower_.head(n).setConstant(kPowerFloor);
  upper_.head(n).setConstant(1.0);
  upper_[0] = std::min(1.0, slew);
  upper_[n - 1] = std::min(1.0, slew);
  lower_.head(n) = lower_.head(n).cwiseMin(upper_.head(n));
  lower_.tail(n).setConstant(model.velocity_min() / model.velocity_max());
  upper_.tail(n).setConstant(1.0);

  slew_rows_ = Eigen::MatrixXd::Zero(2 * (n - 1), 2 * n);
  slew_bounds_.resize(2 * (n - 1));
  const auto& s = nodes_.node_steps();
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    const double allowed = static_cast<double>(s[i + 1] - s[i]) * slew;
    slew_rows_(2 * i, i + 1) = 1.0;
    slew_rows_(2 * i, i) = -1.0;
    slew_rows_(2 * i + 1, i + 1) = -1.0;
    slew_rows_(2 * i + 1, i) = 1.0;
    slew_bounds_[2 * i] = allowed;
    slew_bounds_[2 * i + 1] = allowed;
  }
  // Travel in units of the scan length: sum_k v_k dt / (x_end - x_start) = 1.
  const double length = model.x_end() - model.x_start();
  travel_row_ = Eigen::VectorXd::Zero(2 * n);
  travel_row_.tail(n) = nodes_.Gather(Eigen::VectorXd::Ones(steps)) *
                        (model.velocity_max() * model.control_dt() / length);
  travel_ = 1.0;
}

ScanSchedule OracleProblem::ScheduleOf(const Eigen::VectorXd& z) const {
  const Eigen::Index n = nodes_.size();
  return {nodes_.Interpolate(z.head(n)) * model_.power_max(),
          nodes_.Interpolate(z.tail(n)) * model_.velocity_max()};
}

double OracleProblem::Cost(const Eigen::VectorXd& z, Eigen::VectorXd* gradient,
                           ScheduleCureModel::Trajectory* workspace) const {
  const ScanSchedule schedule = ScheduleOf(z);
  if (gradient == nullptr) return model_.Deviation(schedule, nullptr);
  ScanSchedule g;
  const double cost = model_.Deviation(schedule, &g, workspace);
  const Eigen::Index n = nodes_.size();
  gradient->resize(2 * n);
  gradient->head(n) = nodes_.Gather(g.power_w) * model_.power_max();
  gradient->tail(n) = nodes_.Gather(g.velocity_mps) * model_.velocity_max();
  return cost;
}

Eigen::VectorXd OracleProblem::Start() const {
  const Eigen::Index n = nodes_.size();
  const std::int64_t steps = nodes_.steps();
  const double slew = kSlewMargin * model_.power_slew_w() / model_.power_max();
  const double length = model_.x_end() - model_.x_start();
  const double v = length / (static_cast<double>(steps) * model_.control_dt());
  Eigen::VectorXd z(2 * n);
  z.tail(n).setConstant(std::clamp(v / model_.velocity_max(), lower_[n], upper_[n]));
  const auto& s = nodes_.node_steps();
  const auto with_level = [&](double level) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const double ramp = slew * static_cast<double>(std::min(s[i] + 1, steps - s[i]));
      z[i] = std::clamp(std::min(level, ramp), lower_[i], upper_[i]);
    }
  };
  // The mean cure over the scan range grows with the level: bisect it onto the set point.
  double lo = kPowerFloor, hi = 1.0;
  for (int i = 0; i < kPowerBisections; ++i) {
    const double mid = 0.5 * (lo + hi);
    with_level(mid);
    if (model_.MeanCure(model_.Play(ScheduleOf(z)).cure) > model_.setpoint()) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  with_level(0.5 * (lo + hi));
  return z;
}

OracleOptimisation OracleProblem::Optimise() const {
  return Optimise(Eigen::VectorXd(), config_.tolerance, config_.max_evaluations);
}

OracleOptimisation OracleProblem::Optimise(const Eigen::VectorXd& from, double tolerance,
                                           int max_evaluations) const {
  OracleOptimisation out;
  out.steps = nodes_.steps();
  const Eigen::VectorXd start = from.size() == num_variables() ? from : Start();
  out.start = ScheduleOf(start);
  out.start_deviation = model_.Play(out.start).deviation;
  out.nodes = start;
  out.schedule = out.start;
  out.deviation = out.start_deviation;

  const auto n = static_cast<unsigned>(num_variables());
  std::unique_ptr<nlopt_opt_s, NloptDeleter> opt(nlopt_create(NLOPT_LD_SLSQP, n));
  if (!opt) return out;
  Callback callback{this, out.start_deviation > 0.0 ? out.start_deviation : 1.0, 0, {}};
  nlopt_set_min_objective(opt.get(), Objective, &callback);
  nlopt_set_lower_bounds(opt.get(), lower_.data());
  nlopt_set_upper_bounds(opt.get(), upper_.data());
  if (slew_rows_.rows() > 0) {
    const std::vector<double> tolerance(static_cast<std::size_t>(slew_rows_.rows()), 1e-12);
    nlopt_add_inequality_mconstraint(opt.get(), static_cast<unsigned>(slew_rows_.rows()), SlewRows,
                                     const_cast<OracleProblem*>(this), tolerance.data());
  }
  nlopt_add_equality_constraint(opt.get(), Travel, const_cast<OracleProblem*>(this), 1e-12);
  nlopt_set_ftol_rel(opt.get(), tolerance);
  nlopt_set_xtol_rel(opt.get(), 1e-3 * tolerance);
  nlopt_set_maxeval(opt.get(), max_evaluations);

  Eigen::VectorXd z = start;
  double minimum = std::numeric_limits<double>::infinity();
  const nlopt_result result = nlopt_optimize(opt.get(), z.data(), &minimum);
  out.status = StatusOf(result);
  out.evaluations = callback.evaluations;
  if (!z.allFinite() || out.status == OracleStatus::kFailed) return out;
  z = z.cwiseMax(lower_).cwiseMin(upper_);
  const ScanSchedule schedule = ScheduleOf(z);
  const double deviation = model_.Play(schedule).deviation;
  if (deviation < out.deviation) {
    out.nodes = z;
    out.schedule = schedule;
    out.deviation = deviation;
  }
  return out;
}

OraclePlan PlanOracleSchedule(const config::Scenario& truth) {
  const ScheduleCureModel model(truth);
  // The search's model: one plant step per control step (five times cheaper, close enough to
  // rank the K), the final optimisation on the exact one.
  config::Scenario coarse_scenario = truth;
  coarse_scenario.time.plant_dt = truth.time.control_dt;
  const ScheduleCureModel coarse(coarse_scenario);
  const config::OracleConfig& config = truth.controller.oracle;
  const double dt = model.control_dt();
  const double length = model.x_end() - model.x_start();
  std::int64_t k_lo = std::max<std::int64_t>(
      1, static_cast<std::int64_t>(std::ceil(length / (model.velocity_max() * dt) - 1e-9)));
  std::int64_t k_hi = model.last_step();
  if (model.velocity_min() > 0.0) {
    k_hi = std::min<std::int64_t>(
        k_hi, static_cast<std::int64_t>(std::floor(length / (model.velocity_min() * dt) + 1e-9)));
  }

  if (config.process_time > 0.0) {
    const auto fixed = static_cast<std::int64_t>(std::llround(config.process_time / dt));
    k_lo = k_hi = std::clamp(fixed, k_lo, std::max(k_lo, k_hi));
  }

  OraclePlan plan;
  std::map<std::int64_t, OracleOptimisation> tried;
  const auto cost_of = [&](std::int64_t k) {
    auto it = tried.find(k);
    if (it == tried.end()) {
      it = tried
               .emplace(
                   k, OracleProblem(coarse, config, k)
                          .Optimise(Eigen::VectorXd(), std::max(kSearchTolerance, config.tolerance),
                                    std::min(kSearchEvaluations, config.max_evaluations)))
               .first;
      plan.search_evaluations += it->second.evaluations;
      ++plan.optimisations;
    }
    return it->second.deviation + config.time_weight * static_cast<double>(k) * dt;
  };

  if (k_lo <= k_hi) {
    // Golden section on the integers of [a, b], one new K per iteration.
    constexpr double kInvPhi = 0.6180339887498949;
    const auto golden = [&](std::int64_t lo, std::int64_t hi) {
      return static_cast<std::int64_t>(std::llround(kInvPhi * static_cast<double>(hi - lo)));
    };
    std::int64_t a = k_lo, b = k_hi;
    std::int64_t c = b - golden(a, b), d = a + golden(a, b);
    while (b - a > 2) {
      if (c >= d) c = d - 1;
      if (c <= a) c = a + 1;
      if (d <= c) d = c + 1;
      if (cost_of(c) <= cost_of(d)) {
        b = d;
        d = c;
        c = b - golden(a, b);
      } else {
        a = c;
        c = d;
        d = a + golden(a, b);
      }
    }
    cost_of(a);
    std::int64_t best = a;
    for (const auto& [k, unused] : tried) {
      if (cost_of(k) < cost_of(best)) best = k;
    }
    const OracleOptimisation& searched = tried.at(best);
    const OracleOptimisation chosen =
        OracleProblem(model, config, best)
            .Optimise(searched.nodes, config.tolerance, config.max_evaluations);
    plan.evaluations += chosen.evaluations;
    plan.schedule = chosen.schedule;
    plan.status = chosen.status;
    plan.steps = best;
    plan.deviation = chosen.deviation;
  }

  // The scenario's open-loop scan, through the actuator's limits: kept if it is better.
  // Its constant velocity and power: the schedule keys are validated only for the open loop.
  config::Scenario constant_scan = truth;
  constant_scan.controller.schedule = {};
  const OpenLoopController open_loop(constant_scan);
  const plant::RasterPath path(truth);  // a strip's: one pass
  const plant::PathProgress one_pass;
  const PlayedScan scan =
      model.Play([&](std::int64_t k, double position, const signals::ActuatorInput& previous) {
        const signals::ControlContext context{static_cast<double>(k) * dt, position, previous,
                                              path.AtPassEnd(position, one_pass)};
        return open_loop.Compute({}, {}, context).input;
      });
  plan.open_loop_deviation = scan.deviation;
  if (plan.steps == 0 || scan.deviation < plan.deviation) {
    plan.open_loop_kept = true;
    plan.steps = static_cast<std::int64_t>(scan.applied.size());
    plan.schedule.power_w.resize(plan.steps);
    plan.schedule.velocity_mps.resize(plan.steps);
    for (std::int64_t k = 0; k < plan.steps; ++k) {
      plan.schedule.power_w[k] = scan.applied[static_cast<std::size_t>(k)].power_w;
      plan.schedule.velocity_mps[k] = scan.applied[static_cast<std::size_t>(k)].velocity_mps;
    }
    plan.deviation = scan.deviation;
  }
  plan.cost = plan.deviation + config.time_weight * static_cast<double>(plan.steps) * dt;
  return plan;
}

}  // namespace curesim::control
