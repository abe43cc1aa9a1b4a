// Cross-field rules of a scenario (per-field bounds are checked while loading, from `Visit`) and
// the resolved output path. Messages read `= value must ...` after the key path, like the loader's.
#include "curesim/config/scenario.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "curesim/common/text.hpp"

namespace curesim::config {
namespace {

// Three significant digits (1.58e+14): a size or a count in a message, not a value to read back.
std::string ApproxText(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  return text;
}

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
// The plant integrates the truth's material; the DEKF's conduction input sub-steps the model's at
// the same step, so a model outside the bound is named at its conductivity.
void CheckFtcsStability(const Scenario& s, IssueList& issues) {
  const double dx = s.target.length / s.target.cells;
  const bool across = s.target.cells_across > 1;
  const double dy = s.target.width / s.target.cells_across;
  // The 5-point stencil across adds 2 lambda / dy^2.
  const auto rate = [dx, dy, across](const MaterialConfig& m) {  // 1/s
    const double along = 2.0 * m.conductivity / (dx * dx);
    return (across ? along + 2.0 * m.conductivity / (dy * dy) + m.heat_loss : along + m.heat_loss) /
           m.heat_capacity;
  };
  const std::string rule =
      across ? " for FTCS stability: plant_dt * (2 * conductivity * (1 / dx^2 + 1 / dy^2) + "
               "heat_loss) / heat_capacity <= 1, dx = target.length / target.cells = " +
                   common::ShortestText(dx) +
                   ", dy = target.width / target.cells_across = " + common::ShortestText(dy)
             : " for FTCS stability: plant_dt * (2 * conductivity / dx^2 + heat_loss) / "
               "heat_capacity <= 1, dx = target.length / target.cells = " +
                   common::ShortestText(dx);
  const double truth_rate = rate(s.material);
  if (s.time.plant_dt * truth_rate > 1.0) {
    issues.Add("time.plant_dt", "= " + common::ShortestText(s.time.plant_dt) +
                                    " must be <= " + common::ShortestText(1.0 / truth_rate) + rule);
    return;
  }
  if (s.time.plant_dt * rate(s.model.material) > 1.0) {
    const MaterialConfig& m = s.model.material;
    const double limit = across ? (m.heat_capacity / s.time.plant_dt - m.heat_loss) /
                                      (2.0 * (1.0 / (dx * dx) + 1.0 / (dy * dy)))
                                : (m.heat_capacity / s.time.plant_dt - m.heat_loss) * dx * dx / 2.0;
    issues.Add("model.material.conductivity",
               "= " + common::ShortestText(m.conductivity) +
                   " must be <= " + common::ShortestText(limit) + rule +
                   " (time.plant_dt = " + common::ShortestText(s.time.plant_dt) + ")");
  }
}

// The points of one axis of an absorption table or map: within the panel, strictly increasing.
void CheckAxis(const std::vector<double>& points, const std::string& key, const char* extent_key,
               double extent, IssueList& issues) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i] < 0.0 || points[i] > extent) {
      issues.Add(Indexed(key, i), "= " + common::ShortestText(points[i]) + " must be in [0, " +
                                      extent_key + " = " + common::ShortestText(extent) + "]");
    }
  }
  issues.StrictlyIncreasing(points, key);
}

void CheckAbsorption(const TargetConfig& target, IssueList& issues) {
  const Profile& a = target.absorption;
  if (a.x.empty() && a.y.empty() && a.values.size() == 1) return;  // a constant
  if (!a.y.empty()) {  // a map: values holds y.size() rows of x.size()
    if (a.values.size() != a.x.size() * a.y.size()) {
      issues.Add("target.absorption.eta",
                 "has " + std::to_string(a.values.size()) + " entries but a map of " +
                     std::to_string(a.y.size()) + " rows (target.absorption.y) of " +
                     std::to_string(a.x.size()) + " (target.absorption.x) needs " +
                     std::to_string(a.x.size() * a.y.size()));
    } else if (a.x.size() < 2 || a.y.size() < 2) {
      issues.Add("target.absorption", "a map needs at least 2 points along x and along y, got " +
                                          std::to_string(a.x.size()) + " by " +
                                          std::to_string(a.y.size()));
    }
    CheckAxis(a.x, "target.absorption.x", "target.length", target.length, issues);
    CheckAxis(a.y, "target.absorption.y", "target.width", target.width, issues);
    return;
  }
  if (a.x.size() != a.values.size()) {
    // Named at eta, the list to fix when the table's points are given by x.
    issues.Add("target.absorption.eta", "has " + std::to_string(a.values.size()) +
                                            " entries but target.absorption.x has " +
                                            std::to_string(a.x.size()));
  } else if (a.x.size() < 2) {
    issues.Add("target.absorption",
               "a table needs at least 2 points, got " + std::to_string(a.x.size()));
  }
  CheckAxis(a.x, "target.absorption.x", "target.length", target.length, issues);
}

// The passes lie on the panel; given one way only. A path of several passes needs a panel with
// cells across. On a panel, the controller is the open loop or the tracking MPC.
void CheckPath(const Scenario& s, IssueList& issues) {
  const PathConfig& p = s.actuator.path;
  if (p.count > 0 && !p.y.empty()) {
    issues.Add("actuator.path.y", "and actuator.path.count = " + std::to_string(p.count) +
                                      " both give the passes; give one of them");
    return;
  }
  if (p.count == 0 && (p.first != 0.0 || p.spacing != 0.0)) {
    issues.Add(p.first != 0.0 ? "actuator.path.first" : "actuator.path.spacing",
               "is given but actuator.path.count = 0; set the number of passes");
  }
  const double width = s.target.width;
  const std::vector<double> passes = PassPositions(s);
  for (std::size_t i = 0; i < passes.size(); ++i) {
    const double y = passes[i];
    const bool on_panel = y >= 0.0 && y <= width;
    if (p.count > 0 && !on_panel) {  // generated: named at the key that put it there
      issues.Add(i == 0 ? "actuator.path.first" : "actuator.path.spacing",
                 "puts pass " + std::to_string(i) + " at y = " + common::ShortestText(y) +
                     ", outside [0, target.width = " + common::ShortestText(width) + "]");
      break;
    }
    if (p.count > 0) continue;
    if (!on_panel && !p.y.empty()) {
      issues.Add(Indexed("actuator.path.y", i),
                 "= " + common::ShortestText(y) +
                     " must be in [0, target.width = " + common::ShortestText(width) + "]");
    }
    if (i > 0 && y == passes[i - 1]) {
      issues.Add(Indexed("actuator.path.y", i),
                 "= " + common::ShortestText(y) + " repeats the pass before it");
    }
  }
  if (p.count > 1 && p.spacing == 0.0) {
    issues.Add("actuator.path.spacing", "= 0 puts every pass on the same line; must be != 0");
  }
  const double margin = s.setpoint.margin;
  const double spread = *std::max_element(passes.begin(), passes.end()) -
                        *std::min_element(passes.begin(), passes.end());
  const double scan_length = s.actuator.x_end - s.actuator.x_start;
  if (margin > 0.0 && 2.0 * margin >= scan_length) {  // an empty scan is actuator.x_start's
    issues.Add("setpoint.margin", "= " + common::ShortestText(margin) +
                                      " leaves nothing of the scan: must be < (actuator.x_end - "
                                      "actuator.x_start) / 2");
  } else if (passes.size() > 1 && 2.0 * margin > spread) {
    issues.Add("setpoint.margin", "= " + common::ShortestText(margin) +
                                      " leaves no row between the first and last pass: must be "
                                      "<= their distance / 2 = " +
                                      common::ShortestText(0.5 * spread));
  }
  const bool across = s.target.cells_across > 1;
  if (!across && passes.size() > 1) {
    issues.Add("actuator.path", "has " + std::to_string(passes.size()) +
                                    " passes but the panel has one cell across; set "
                                    "target.cells_across");
  }
  if (across && s.controller.type != ControllerType::kOpenLoop &&
      !(s.controller.type == ControllerType::kMpc &&
        s.controller.mpc.formulation == MpcFormulation::kTracking)) {
    issues.Add(s.controller.type == ControllerType::kMpc ? "controller.mpc.formulation"
                                                         : "controller.type",
               "must be open_loop or the tracking mpc on a panel with cells across "
               "(target.cells_across = " +
                   std::to_string(s.target.cells_across) + ")");
  }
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

// An open-loop value is what the actuator is asked for: outside the actuator's limits it would be
// clamped without a word, so it is an error. The MPC never reads these keys (nor the schedule), so
// they are checked only when the controller is the open loop.
void CheckLimit(double value, const std::string& key, const char* relation, const char* limit_key,
                double limit, IssueList& issues) {
  const bool within = relation[0] == '<' ? value <= limit : value >= limit;
  if (within) return;
  issues.Add(key, "= " + common::ShortestText(value) + " must be " + relation + " " + limit_key +
                      " = " + common::ShortestText(limit));
}

void CheckOpenLoopPower(double power, const std::string& key, const Scenario& s,
                        IssueList& issues) {
  CheckLimit(power, key, "<=", "source.power_max", s.source.power_max, issues);
}

// Against velocity limits that are consistent (else that is the one issue, CheckActuator's).
void CheckOpenLoopVelocity(double velocity, const std::string& key, const Scenario& s,
                           IssueList& issues) {
  const ActuatorConfig& a = s.actuator;
  if (a.velocity_min > a.velocity_max) return;
  CheckLimit(velocity, key, "<=", "actuator.velocity_max", a.velocity_max, issues);
  CheckLimit(velocity, key, ">=", "actuator.velocity_min", a.velocity_min, issues);
}

void CheckOpenLoop(const Scenario& scenario, IssueList& issues) {
  const ControllerConfig& c = scenario.controller;
  if (c.type != ControllerType::kOpenLoop) return;
  CheckOpenLoopPower(c.power, "controller.power", scenario, issues);
  CheckOpenLoopVelocity(c.velocity, "controller.velocity", scenario, issues);
  const ScheduleConfig& s = c.schedule;
  for (std::size_t i = 0; i < s.power.size(); ++i) {
    CheckOpenLoopPower(s.power[i], Indexed("controller.schedule.power", i), scenario, issues);
  }
  for (std::size_t i = 0; i < s.velocity.size(); ++i) {
    CheckOpenLoopVelocity(s.velocity[i], Indexed("controller.schedule.velocity", i), scenario,
                          issues);
  }
  const bool given = !s.t.empty() || !s.velocity.empty() || !s.power.empty();
  if (given && (s.velocity.size() != s.t.size() || s.power.size() != s.t.size())) {
    issues.Add("controller.schedule", "t, velocity and power must have the same length, got " +
                                          std::to_string(s.t.size()) + ", " +
                                          std::to_string(s.velocity.size()) + " and " +
                                          std::to_string(s.power.size()));
  }
  issues.StrictlyIncreasing(s.t, "controller.schedule.t");
}

void CheckHorizon(const HorizonConfig& h, IssueList& issues) {
  if (h.control > h.prediction) {
    issues.Add("controller.horizon.control",
               "= " + std::to_string(h.control) +
                   " must be <= controller.horizon.prediction = " + std::to_string(h.prediction));
  }
}

// A count as text: exact while it is small enough to read, then three significant digits.
std::string CountText(double count) {
  if (count < 1.0e6) return std::to_string(static_cast<long long>(count));
  return ApproxText(count);
}

// The history and the plant's work of a run that lasts its whole t_end, against the budgets;
// computed in doubles, so that no count can overflow before it is compared.
void CheckRunCost(const Scenario& s, IssueList& issues) {
  const RunCost cost = EstimateRunCost(s);
  const std::string cells = CountText(static_cast<double>(s.target.cells) * s.target.cells_across);
  if (cost.substeps > kMaxSubstepsPerControlStep) {
    issues.Add("time.plant_dt",
               "= " + common::ShortestText(s.time.plant_dt) + " gives " + CountText(cost.substeps) +
                   " plant steps per control step (time.control_dt = " +
                   common::ShortestText(s.time.control_dt) + "), more than the budget of " +
                   CountText(kMaxSubstepsPerControlStep) + "; use a longer time.plant_dt");
  }
  if (cost.history_bytes > kMaxHistoryBytes) {
    issues.Add("time.t_end",
               "= " + common::ShortestText(s.time.t_end) + ": the run's history would hold " +
                   ApproxText(cost.history_bytes) + " bytes (" + CountText(cost.records) +
                   " control steps of " + cells +
                   " cells; target.cells, time.control_dt), more than the budget of " +
                   ApproxText(kMaxHistoryBytes) +
                   " bytes; shorten time.t_end, use fewer target.cells or a longer "
                   "time.control_dt");
  }
  // Reported only when the counts it multiplies are each within their budgets above.
  if (cost.substeps <= kMaxSubstepsPerControlStep && cost.history_bytes <= kMaxHistoryBytes &&
      cost.plant_cell_steps > kMaxPlantCellSteps) {
    issues.Add("time.plant_dt",
               "= " + common::ShortestText(s.time.plant_dt) + ": the plant would make " +
                   ApproxText(cost.plant_cell_steps) + " cell updates (" +
                   CountText(cost.substeps) + " plant steps per control step, " +
                   CountText(cost.records - 1.0) + " control steps, " + cells +
                   " cells; time.t_end, target.cells), more than the budget of " +
                   ApproxText(kMaxPlantCellSteps) +
                   "; use a longer time.plant_dt, a shorter time.t_end or fewer target.cells");
  }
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
  const int across = DekfCellGroupAcross(s);
  if (s.target.cells_across % across != 0 ||
      (s.target.cells_across > 1 && s.target.cells_across / across < 2)) {
    issues.Add("estimator.dekf.cell_size",
               "= " + common::ShortestText(s.estimator.dekf.cell_size) + " groups " +
                   std::to_string(across) +
                   " plant cells across per filter cell (dy = target.width / target.cells_across "
                   "= " +
                   common::ShortestText(s.target.width / s.target.cells_across) +
                   "), which must divide target.cells_across = " +
                   std::to_string(s.target.cells_across) + " and leave at least 2 rows");
  }
}

}  // namespace

namespace {

// floor(value) as an int64, saturating: a double beyond the range has no int64 (UB to convert).
// The counts in doubles, before any integer type: the loop's (saturated to int64 below) and the
// cost estimate's (beyond every integer type for a bad scenario) come from the same expressions.
double ControlStepsToEnd(const Scenario& s) { return s.time.t_end / s.time.control_dt + 1e-9; }
double RoundedSubsteps(double period_s, double step_s) { return std::round(period_s / step_s); }

std::int64_t SaturatingFloor(double value) {
  constexpr double kLimit = 9.2233720368547748e18;  // 2^63, the first double beyond int64
  if (!(value < kLimit)) return std::numeric_limits<std::int64_t>::max();
  if (value < 0.0) return 0;
  return static_cast<std::int64_t>(std::floor(value));
}

}  // namespace

std::int64_t LastControlStep(const Scenario& s) { return SaturatingFloor(ControlStepsToEnd(s)); }

std::int64_t SubstepsPerPeriod(double period_s, double step_s) {
  return std::max<std::int64_t>(1, SaturatingFloor(RoundedSubsteps(period_s, step_s)));
}

std::int64_t PlantSubsteps(const Scenario& s) {
  return SubstepsPerPeriod(s.time.control_dt, s.time.plant_dt);
}

RunCost EstimateRunCost(const Scenario& s) {
  RunCost cost;
  const double cells = static_cast<double>(s.target.cells) * s.target.cells_across;
  const double last_step = std::floor(ControlStepsToEnd(s));
  cost.records = std::max(0.0, last_step) + 1.0;
  cost.substeps = std::max(1.0, RoundedSubsteps(s.time.control_dt, s.time.plant_dt));
  cost.plant_cell_steps = (cost.records - 1.0) * cost.substeps * cells;
  const double scalar_bytes = kHistoryScalarBytesPerRecord +
                              (s.target.cells_across > 1 ? kHistoryPanelScalarBytesPerRecord : 0.0);
  cost.history_bytes = cost.records * (kHistoryArraysPerRecord * cells * 8.0 + scalar_bytes);
  return cost;
}

int DekfCellGroup(const Scenario& s) {
  const double dx = s.target.length / s.target.cells;
  return std::max(1, static_cast<int>(std::lround(s.estimator.dekf.cell_size / dx)));
}

int DekfCellGroupAcross(const Scenario& s) {
  if (s.target.cells_across <= 1) return 1;
  const double dy = s.target.width / s.target.cells_across;
  return std::max(1, static_cast<int>(std::lround(s.estimator.dekf.cell_size / dy)));
}

std::vector<ConfigIssue> ValidateScenario(const Scenario& scenario) {
  IssueList issues;
  CheckTime(scenario.time, issues);
  CheckFtcsStability(scenario, issues);
  CheckAbsorption(scenario.target, issues);
  CheckActuator(scenario, issues);
  CheckPath(scenario, issues);
  CheckOpenLoop(scenario, issues);
  CheckHorizon(scenario.controller.horizon, issues);
  CheckDekfGrid(scenario, issues);
  CheckRunCost(scenario, issues);
  return issues.Take();
}

void ModelFromTruth(Scenario& scenario) {
  scenario.model.material = scenario.material;
  scenario.model.source = scenario.source;
}

Scenario BeliefOf(const Scenario& scenario) {
  Scenario belief = scenario;
  belief.material = scenario.model.material;
  belief.source = scenario.model.source;
  return belief;
}

namespace {

// The fields of a material or source section, to compare the model with the truth.
class FieldList {
 public:
  struct Field {
    std::string key;
    double value;
    std::string text;
  };
  explicit FieldList(std::string prefix) : prefix_(std::move(prefix)) {}
  void Number(const char* key, double value, const Bounds&, const char*) {
    fields_.push_back({prefix_ + key, value, common::ShortestText(value)});
  }
  void Boolean(const char* key, bool value, const char*) {
    fields_.push_back({prefix_ + key, value ? 1.0 : 0.0, value ? "true" : "false"});
  }
  const std::vector<Field>& fields() const { return fields_; }

 private:
  std::string prefix_;
  std::vector<Field> fields_;
};

template <class Section>
void AddDifferences(Section truth, Section model, const std::string& prefix,
                    std::vector<ModelError>& errors) {
  FieldList truth_fields(prefix), model_fields(prefix);
  truth.Visit(truth_fields);
  model.Visit(model_fields);
  for (std::size_t i = 0; i < truth_fields.fields().size(); ++i) {
    const FieldList::Field& believed = model_fields.fields()[i];
    const FieldList::Field& true_field = truth_fields.fields()[i];
    if (believed.value != true_field.value) {
      errors.push_back({believed.key, believed.text, true_field.text});
    }
  }
}

}  // namespace

std::vector<ModelError> ModelErrors(const Scenario& scenario) {
  std::vector<ModelError> errors;
  AddDifferences(scenario.material, scenario.model.material, "model.material.", errors);
  AddDifferences(scenario.source, scenario.model.source, "model.source.", errors);
  return errors;
}

std::vector<double> PassPositions(const Scenario& s) {
  const PathConfig& p = s.actuator.path;
  if (p.count > 0) {
    std::vector<double> y;
    for (int i = 0; i < p.count; ++i) y.push_back(p.first + i * p.spacing);
    return y;
  }
  if (!p.y.empty()) return p.y;
  return {0.5 * s.target.width};
}

std::string ResolvedOutputPath(const Scenario& scenario) {
  if (!scenario.output.path.empty()) return scenario.output.path;
  return "results/" + scenario.name + ".h5";
}

}  // namespace curesim::config
