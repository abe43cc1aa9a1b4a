// The run-file layout tables (run_file_layout.hpp) and their Markdown form.
#include "curesim/io/run_file_layout.hpp"

#include <span>
#include <string>

#include "curesim/io/run_file.hpp"
#include "curesim/version.hpp"

namespace curesim::io {
namespace {

using Content = const RunFileContent&;

std::span<const double> Doubles(const Eigen::VectorXd& v) {
  return {v.data(), static_cast<std::size_t>(v.size())};
}

constexpr GroupLayout kGroups[] = {
    {"/", "provenance attributes, and the dimension scales /x and /time"},
    {"/plant", "the simulated truth"},
    {"/sensor", "what the IR camera measured"},
    {"/estimate", "the estimator's output after each frame"},
    {"/actuator", "the input applied over [time[k], time[k+1])"},
    {"/controller", "the controller's report per step"},
    {"/metrics", "the run's figures of merit, one attribute each"},
    {"/input", "what the run was made from"},
};

// In creation order within each group: the order changes the file's bytes.
constexpr DatasetLayout kDatasets[] = {
    {"/x", Dims::kX, ElementType::kFloat64, "m", "cell centres",
     [](Content c) -> DatasetValues { return Doubles(c.history.x); }},
    {"/time", Dims::kTime, ElementType::kFloat64, "s", "control-step times",
     [](Content c) -> DatasetValues { return std::span(c.history.time); }},
    {"/plant/cure", Dims::kTimeX, ElementType::kFloat64, "1", "true cure conversion alpha",
     [](Content c) -> DatasetValues { return std::span(c.history.plant_cure); }},
    {"/plant/temperature", Dims::kTimeX, ElementType::kFloat64, "K", "true temperature",
     [](Content c) -> DatasetValues { return std::span(c.history.plant_temperature); }},
    {"/plant/absorption", Dims::kX, ElementType::kFloat64, "1", "true absorption eta(x)",
     [](Content c) -> DatasetValues { return Doubles(c.history.absorption); }},
    {"/sensor/temperature", Dims::kTimeX, ElementType::kFloat64, "K", "camera frames",
     [](Content c) -> DatasetValues { return std::span(c.history.sensor_temperature); }},
    {"/estimate/cure", Dims::kTimeX, ElementType::kFloat64, "1", "estimated cure conversion",
     [](Content c) -> DatasetValues { return std::span(c.history.estimate_cure); }},
    {"/estimate/absorption", Dims::kTimeX, ElementType::kFloat64, "1", "estimated absorption eta",
     [](Content c) -> DatasetValues { return std::span(c.history.estimate_absorption); }},
    {"/estimate/cure_std", Dims::kTimeX, ElementType::kFloat64, "1",
     "standard deviation of the cure estimate",
     [](Content c) -> DatasetValues { return std::span(c.history.estimate_cure_std); }},
    {"/estimate/absorption_std", Dims::kTimeX, ElementType::kFloat64, "1",
     "standard deviation of the absorption estimate",
     [](Content c) -> DatasetValues { return std::span(c.history.estimate_absorption_std); }},
    {"/estimate/thermal_gain", Dims::kTime, ElementType::kFloat64, "K",
     "estimated thermal gain G = dH M_init / rho_c (the model's where not estimated)",
     [](Content c) -> DatasetValues { return std::span(c.history.estimate_thermal_gain); }},
    {"/estimate/thermal_gain_std", Dims::kTime, ElementType::kFloat64, "K",
     "standard deviation of the thermal gain estimate (0: not estimated)",
     [](Content c) -> DatasetValues { return std::span(c.history.estimate_thermal_gain_std); }},
    {"/actuator/position", Dims::kTime, ElementType::kFloat64, "m", "source position",
     [](Content c) -> DatasetValues { return std::span(c.history.position); }},
    {"/actuator/velocity", Dims::kTime, ElementType::kFloat64, "m/s", "source velocity",
     [](Content c) -> DatasetValues { return std::span(c.history.velocity); }},
    {"/actuator/power", Dims::kTime, ElementType::kFloat64, "W", "source power",
     [](Content c) -> DatasetValues { return std::span(c.history.power); }},
    {"/controller/solve_time", Dims::kTime, ElementType::kFloat64, "s",
     "wall-clock time of the controller step",
     [](Content c) -> DatasetValues { return std::span(c.history.solve_time); }},
    {"/controller/status", Dims::kTime, ElementType::kInt32, "1",
     "solver status: 0 not run, 1 solved, 2 max iterations, 3 infeasible, 4 invalid problem, 5 "
     "failed, 6 invalid estimate (docs/mpc.md section 9)",
     [](Content c) -> DatasetValues { return std::span(c.history.solver_status); }},
    {"/controller/iterations", Dims::kTime, ElementType::kInt32, "1", "solver iterations",
     [](Content c) -> DatasetValues { return std::span(c.history.solver_iterations); }},
    {"/controller/cost", Dims::kTime, ElementType::kFloat64, "1", "optimal cost of the step",
     [](Content c) -> DatasetValues { return std::span(c.history.solver_cost); }},
    {"/input/scenario", Dims::kScalar, ElementType::kString, "",
     "the resolved scenario as YAML (`curesim run` on it reproduces the run)",
     [](Content c) -> DatasetValues { return std::string_view(c.resolved_scenario_yaml); }},
};

// In creation order, which changes the file's bytes.
constexpr AttributeLayout kAttributes[] = {
    {"/", "software", ElementType::kString, "`curesim`",
     [](Content) -> AttributeValue { return kSoftwareName; }},
    {"/", "software_version", ElementType::kString, "the version (`curesim --version`)",
     [](Content) -> AttributeValue { return kSoftwareVersion; }},
    {"/", "git_commit", ElementType::kString, "the commit built, `-dirty` if modified",
     [](Content) -> AttributeValue { return kGitCommit; }},
    {"/", "created", ElementType::kString, "when the run began, ISO 8601 UTC",
     [](Content c) -> AttributeValue { return c.provenance.created; }},
    {"/", "host", ElementType::kString, "the machine that ran it",
     [](Content c) -> AttributeValue { return c.provenance.host; }},
    {"/", "seed", ElementType::kInt64, "the camera-noise seed",
     [](Content c) -> AttributeValue { return c.provenance.seed; }},
    {"/", "command_line", ElementType::kString, "the command line of the run",
     [](Content c) -> AttributeValue { return c.provenance.command_line; }},
    {"/", "status", ElementType::kString,
     "`complete` when the source finished at `x_end`, otherwise why not",
     [](Content c) -> AttributeValue { return c.provenance.status; }},
    {"/metrics", kEachMetric, ElementType::kFloat64,
     "`cure_mean`, `cure_rms_deviation`, `cure_max_deviation` (final cure over the cells in "
     "[x_start, x_end]), `process_time`, `energy` (integral of power, J), `peak_temperature`, "
     "`solve_time_median`, `solve_time_max`, `estimate_cure_rms_error`, "
     "`estimate_absorption_rms_error`, `estimate_absorption_max_relative_error`, "
     "`estimate_thermal_gain_error` (final G estimate / true G - 1)",
     nullptr},
};

std::string DimsText(Dims dims) {
  if (dims == Dims::kScalar) return "scalar";
  std::string out;
  for (std::string_view name : DimNames(dims)) out += (out.empty() ? "" : ", ") + std::string(name);
  return "(" + out + ")";
}

std::string Code(std::string_view text) { return std::string("`").append(text).append("`"); }

}  // namespace

std::vector<std::string_view> DimNames(Dims dims) {
  switch (dims) {
    case Dims::kScalar:
      return {};
    case Dims::kX:
      return {"x"};
    case Dims::kTime:
      return {"time"};
    case Dims::kTimeX:
      return {"time", "x"};
  }
  return {};
}

std::string_view ToString(ElementType type) {
  switch (type) {
    case ElementType::kFloat64:
      return "float64";
    case ElementType::kInt32:
      return "int32";
    case ElementType::kInt64:
      return "int64";
    case ElementType::kString:
      return "string";
  }
  return "?";
}

std::span<const GroupLayout> RunFileGroups() { return kGroups; }
std::span<const DatasetLayout> RunFileDatasets() { return kDatasets; }
std::span<const AttributeLayout> RunFileAttributes() { return kAttributes; }

std::string FormatRunFileLayoutMarkdown() {
  std::string out = std::string(kLayoutBeginMarker) + "\n\n";
  out += "| dataset | dims | dtype | units | content |\n|---|---|---|---|---|\n";
  for (const DatasetLayout& d : kDatasets) {
    out += "| " + Code(d.path) + " | " + DimsText(d.dims) + " | " + Code(ToString(d.type)) + " | " +
           (d.units.empty() ? "" : Code(d.units)) + " | " + std::string(d.content) + " |\n";
  }
  out += "\n| attribute | dtype | content |\n|---|---|---|\n";
  for (const AttributeLayout& a : kAttributes) {
    const std::string object(a.object);
    const std::string name = a.name == kEachMetric ? "NAME" : std::string(a.name);
    out += "| " + Code(object + "@" + name) + " | " + Code(ToString(a.type)) + " | " +
           std::string(a.content) + " |\n";
  }
  return out + "\n" + std::string(kLayoutEndMarker) + "\n";
}

}  // namespace curesim::io
