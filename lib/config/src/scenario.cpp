// Cross-field rules of a scenario (per-field bounds are checked while loading, from `Visit`) and
// the resolved output path. Messages read `= value must ...` after the key path, like the loader's.
#include "curesim/config/scenario.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "curesim/common/text.hpp"

namespace curesim::config {
namespace {

std::string Indexed(const std::string& key, std::size_t i) {
  return key + "[" + std::to_string(i) + "]";
}

class IssueList {
 public:
  void Add(std::string key_path, std::string message) {
    issues_.push_back({std::move(key_path), std::move(message)});
  }

  // Each entry must exceed the one before it (interpolation tables).
  void StrictlyIncreasing(const std::vector<double>& values, const std::string& key) {
    for (std::size_t i = 1; i < values.size(); ++i) {
      if (!(values[i] > values[i - 1])) {
        Add(Indexed(key, i), "= " + common::ShortestText(values[i]) + " must be > " +
                                 Indexed(key, i - 1) + " = " + common::ShortestText(values[i - 1]) +
                                 " (strictly increasing)");
      }
    }
  }

  std::vector<ConfigIssue> Take() { return std::move(issues_); }

 private:
  std::vector<ConfigIssue> issues_;
};

void CheckTime(const TimeConfig& t, IssueList& issues) {
  // The controller holds its input over a whole number of plant steps.
  const double ratio = t.control_dt / t.plant_dt;
  const double steps = std::round(ratio);
  if (steps < 1.0 || std::abs(ratio - steps) > 1e-9 * ratio) {
    issues.Add("time.control_dt", "= " + common::ShortestText(t.control_dt) +
                                      " must be an integer multiple of time.plant_dt = " +
                                      common::ShortestText(t.plant_dt));
  }
  if (t.t_end < t.control_dt) {
    issues.Add("time.t_end",
               "= " + common::ShortestText(t.t_end) +
                   " must be >= time.control_dt = " + common::ShortestText(t.control_dt));
  }
}

// FTCS on the heat equation with loss is stable when dt * (2 lambda / dx^2 + h) / rho_c <= 1.
void CheckFtcsStability(const Scenario& s, IssueList& issues) {
  const double dx = s.target.length / s.target.cells;
  const MaterialConfig& m = s.material;
  const double rate = (2.0 * m.conductivity / (dx * dx) + m.heat_loss) / m.heat_capacity;  // 1/s
  if (s.time.plant_dt * rate > 1.0) {
    issues.Add("time.plant_dt",
               "= " + common::ShortestText(s.time.plant_dt) +
                   " must be <= " + common::ShortestText(1.0 / rate) +
                   " for FTCS stability: plant_dt * (2 * conductivity / dx^2 + heat_loss) / "
                   "heat_capacity <= 1, dx = target.length / target.cells = " +
                   common::ShortestText(dx));
  }
}

void CheckAbsorption(const TargetConfig& target, IssueList& issues) {
  const Profile& a = target.absorption;
  if (a.x.empty() && a.values.size() == 1) return;  // a constant
  if (a.x.size() != a.values.size()) {
    issues.Add("target.absorption", "x has " + std::to_string(a.x.size()) +
                                        " entries but eta has " + std::to_string(a.values.size()));
  } else if (a.x.size() < 2) {
    issues.Add("target.absorption",
               "a table needs at least 2 points, got " + std::to_string(a.x.size()));
  }
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    if (a.x[i] < 0.0 || a.x[i] > target.length) {
      issues.Add(Indexed("target.absorption.x", i), "= " + common::ShortestText(a.x[i]) +
                                                        " must be in [0, target.length = " +
                                                        common::ShortestText(target.length) + "]");
    }
  }
  issues.StrictlyIncreasing(a.x, "target.absorption.x");
}

void CheckActuator(const Scenario& s, IssueList& issues) {
  const ActuatorConfig& a = s.actuator;
  if (!(a.x_start < a.x_end)) {
    issues.Add("actuator.x_start",
               "= " + common::ShortestText(a.x_start) +
                   " must be < actuator.x_end = " + common::ShortestText(a.x_end));
  }
  if (a.x_end > s.target.length) {
    issues.Add("actuator.x_end",
               "= " + common::ShortestText(a.x_end) +
                   " must be <= target.length = " + common::ShortestText(s.target.length));
  }
  if (a.velocity_min > a.velocity_max) {
    issues.Add("actuator.velocity_min",
               "= " + common::ShortestText(a.velocity_min) +
                   " must be <= actuator.velocity_max = " + common::ShortestText(a.velocity_max));
  }
}

void CheckController(const ControllerConfig& c, double power_max, IssueList& issues) {
  if (c.power > power_max) {
    issues.Add("controller.power",
               "= " + common::ShortestText(c.power) +
                   " must be <= source.power_max = " + common::ShortestText(power_max));
  }
  for (std::size_t i = 0; i < c.schedule.power.size(); ++i) {
    if (c.schedule.power[i] > power_max) {
      issues.Add(Indexed("controller.schedule.power", i),
                 "= " + common::ShortestText(c.schedule.power[i]) +
                     " must be <= source.power_max = " + common::ShortestText(power_max));
    }
  }
  if (c.horizon.control > c.horizon.prediction) {
    issues.Add("controller.horizon.control", "= " + std::to_string(c.horizon.control) +
                                                 " must be <= controller.horizon.prediction = " +
                                                 std::to_string(c.horizon.prediction));
  }
  const ScheduleConfig& s = c.schedule;
  const bool given = !s.t.empty() || !s.velocity.empty() || !s.power.empty();
  if (given && (s.velocity.size() != s.t.size() || s.power.size() != s.t.size())) {
    issues.Add("controller.schedule", "t, velocity and power must have the same length, got " +
                                          std::to_string(s.t.size()) + ", " +
                                          std::to_string(s.velocity.size()) + " and " +
                                          std::to_string(s.power.size()));
  }
  issues.StrictlyIncreasing(s.t, "controller.schedule.t");
}

void CheckDekfGrid(const Scenario& s, IssueList& issues) {
  if (s.estimator.type != EstimatorType::kDekf) return;
  const int group = DekfCellGroup(s);
  if (s.target.cells % group != 0) {
    issues.Add("estimator.dekf.cell_size",
               "= " + common::ShortestText(s.estimator.dekf.cell_size) + " groups " +
                   std::to_string(group) +
                   " plant cells per filter cell (dx = target.length / target.cells = " +
                   common::ShortestText(s.target.length / s.target.cells) +
                   "), which must divide target.cells = " + std::to_string(s.target.cells));
  }
}

}  // namespace

int DekfCellGroup(const Scenario& s) {
  const double dx = s.target.length / s.target.cells;
  return std::max(1, static_cast<int>(std::lround(s.estimator.dekf.cell_size / dx)));
}

std::vector<ConfigIssue> ValidateScenario(const Scenario& scenario) {
  IssueList issues;
  CheckTime(scenario.time, issues);
  CheckFtcsStability(scenario, issues);
  CheckAbsorption(scenario.target, issues);
  CheckActuator(scenario, issues);
  CheckController(scenario.controller, scenario.source.power_max, issues);
  CheckDekfGrid(scenario, issues);
  return issues.Take();
}

std::string ResolvedOutputPath(const Scenario& scenario) {
  if (!scenario.output.path.empty()) return scenario.output.path;
  return "results/" + scenario.name + ".h5";
}

}  // namespace curesim::config
