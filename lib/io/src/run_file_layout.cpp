// The run-file layout tables (run_file_layout.hpp) and their Markdown form.
#include "curesim/io/run_file_layout.hpp"

#include <span>
#include <string>
#include <vector>

#include "curesim/io/run_file.hpp"
#include "curesim/version.hpp"

namespace curesim::io {
namespace {

using Content = const RunFileContent&;

std::span<const double> Doubles(const Eigen::VectorXd& v) {
  return {v.data(), static_cast<std::size_t>(v.size())};
}

// The last record, row K - 1, of a K x N history (or the one record of a history that keeps the
// last alone); empty when there is none or the history has not that many values, which the
// writer then reports as a count that is not N.
std::span<const double> LastRecord(const std::vector<double>& history, Content c) {
  return c.history.LastFrame(history);
}

constexpr LevelSet kAtFullFinal = kAtFull | kAtFinal;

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
    {"/x", Dims::kXAxis, ElementType::kFloat64, "m", kAtFullFinal, "cell centres",
     [](Content c) -> DatasetValues { return Doubles(c.history.x); }},
    {"/y", Dims::kY, ElementType::kFloat64, "m", kAtFullFinal,
     "row centres (a panel with cells across)",
     [](Content c) -> DatasetValues { return Doubles(c.history.y); }, false, true},
    {"/time", Dims::kTime, ElementType::kFloat64, "s", kAtFullFinal, "control-step times",
     [](Content c) -> DatasetValues { return std::span(c.history.time); }},
    {"/frame_time", Dims::kFrameTime, ElementType::kFloat64, "s", kAtFull,
     "times of the records the (time, [y,] x) histories keep when `output.frame_interval` k > 1: "
     "every k-th control step and the last (their time axis then)",
     [](Content c) -> DatasetValues { return std::span(c.history.frame_time); }, false, false,
     true},
    {"/plant/cure", Dims::kTimeX, ElementType::kFloat64, "1", kAtFull, "true cure conversion alpha",
     [](Content c) -> DatasetValues { return std::span(c.history.plant_cure); }},
    {"/plant/temperature", Dims::kTimeX, ElementType::kFloat64, "K", kAtFull, "true temperature",
     [](Content c) -> DatasetValues { return std::span(c.history.plant_temperature); }},
    {"/plant/absorption", Dims::kX, ElementType::kFloat64, "1", kAtFullFinal,
     "true absorption eta(x)",
     [](Content c) -> DatasetValues { return Doubles(c.history.absorption); }},
    {"/plant/final_cure", Dims::kX, ElementType::kFloat64, "1", kAtFinal,
     "true cure conversion at the last record (/plant/cure[K-1])",
     [](Content c) -> DatasetValues { return LastRecord(c.history.plant_cure, c); }},
    {"/plant/final_temperature", Dims::kX, ElementType::kFloat64, "K", kAtFinal,
     "true temperature at the last record",
     [](Content c) -> DatasetValues { return LastRecord(c.history.plant_temperature, c); }},
    {"/sensor/temperature", Dims::kTimeX, ElementType::kFloat64, "K", kAtFull,
     "camera frames (`output.frames`)",
     [](Content c) -> DatasetValues { return std::span(c.history.sensor_temperature); }, true},
    {"/sensor/final_temperature", Dims::kX, ElementType::kFloat64, "K", kAtFinal,
     "the last camera frame (`output.frames`)",
     [](Content c) -> DatasetValues { return LastRecord(c.history.sensor_temperature, c); }, true},
    {"/estimate/cure", Dims::kTimeX, ElementType::kFloat64, "1", kAtFull,
     "estimated cure conversion",
     [](Content c) -> DatasetValues { return std::span(c.history.estimate_cure); }},
    {"/estimate/absorption", Dims::kTimeX, ElementType::kFloat64, "1", kAtFull,
     "estimated absorption eta",
     [](Content c) -> DatasetValues { return std::span(c.history.estimate_absorption); }},
    {"/estimate/cure_std", Dims::kTimeX, ElementType::kFloat64, "1", kAtFull,
     "standard deviation of the cure estimate",
     [](Content c) -> DatasetValues { return std::span(c.history.estimate_cure_std); }},
    {"/estimate/absorption_std", Dims::kTimeX, ElementType::kFloat64, "1", kAtFull,
     "standard deviation of the absorption estimate",
     [](Content c) -> DatasetValues { return std::span(c.history.estimate_absorption_std); }},
    {"/estimate/thermal_gain", Dims::kTime, ElementType::kFloat64, "K", kAtFullFinal,
     "estimated thermal gain G = dH M_init / rho_c (the model's where not estimated)",
     [](Content c) -> DatasetValues { return std::span(c.history.estimate_thermal_gain); }},
    {"/estimate/thermal_gain_std", Dims::kTime, ElementType::kFloat64, "K", kAtFullFinal,
     "standard deviation of the thermal gain estimate (0: not estimated)",
     [](Content c) -> DatasetValues { return std::span(c.history.estimate_thermal_gain_std); }},
    {"/estimate/final_cure", Dims::kX, ElementType::kFloat64, "1", kAtFinal,
     "estimated cure conversion at the last record",
     [](Content c) -> DatasetValues { return LastRecord(c.history.estimate_cure, c); }},
    {"/estimate/final_absorption", Dims::kX, ElementType::kFloat64, "1", kAtFinal,
     "estimated absorption eta at the last record",
     [](Content c) -> DatasetValues { return LastRecord(c.history.estimate_absorption, c); }},
    {"/estimate/final_cure_std", Dims::kX, ElementType::kFloat64, "1", kAtFinal,
     "standard deviation of the cure estimate at the last record",
     [](Content c) -> DatasetValues { return LastRecord(c.history.estimate_cure_std, c); }},
    {"/estimate/final_absorption_std", Dims::kX, ElementType::kFloat64, "1", kAtFinal,
     "standard deviation of the absorption estimate at the last record",
     [](Content c) -> DatasetValues { return LastRecord(c.history.estimate_absorption_std, c); }},
    {"/actuator/position", Dims::kTime, ElementType::kFloat64, "m", kAtFullFinal,
     "source position (x)",
     [](Content c) -> DatasetValues { return std::span(c.history.position); }},
    {"/actuator/position_y", Dims::kTime, ElementType::kFloat64, "m", kAtFullFinal,
     "source position across, y (a panel with cells across)",
     [](Content c) -> DatasetValues { return std::span(c.history.position_y); }, false, true},
    {"/actuator/arc_length", Dims::kTime, ElementType::kFloat64, "m", kAtFullFinal,
     "arc length s travelled along the raster path (a panel with cells across)",
     [](Content c) -> DatasetValues { return std::span(c.history.arc_length); }, false, true},
    {"/actuator/velocity", Dims::kTime, ElementType::kFloat64, "m/s", kAtFullFinal,
     "source velocity", [](Content c) -> DatasetValues { return std::span(c.history.velocity); }},
    {"/actuator/power", Dims::kTime, ElementType::kFloat64, "W", kAtFullFinal, "source power",
     [](Content c) -> DatasetValues { return std::span(c.history.power); }},
    {"/controller/solve_time", Dims::kTime, ElementType::kFloat64, "s", kAtFullFinal,
     "wall-clock time of the controller step",
     [](Content c) -> DatasetValues { return std::span(c.history.solve_time); }},
    {"/controller/status", Dims::kTime, ElementType::kInt32, "1", kAtFullFinal,
     "solver status: 0 not run, 1 solved, 2 max iterations, 3 infeasible, 4 invalid problem, 5 "
     "failed, 6 invalid estimate (docs/mpc.md section 9)",
     [](Content c) -> DatasetValues { return std::span(c.history.solver_status); }},
    {"/controller/iterations", Dims::kTime, ElementType::kInt32, "1", kAtFullFinal,
     "solver iterations",
     [](Content c) -> DatasetValues { return std::span(c.history.solver_iterations); }},
    {"/controller/cost", Dims::kTime, ElementType::kFloat64, "1", kAtFullFinal,
     "optimal cost of the step; NaN where no QP was solved (status 0)",
     [](Content c) -> DatasetValues { return std::span(c.history.solver_cost); }},
    {"/input/scenario", Dims::kScalar, ElementType::kString, "", kAtEveryLevel,
     "the resolved scenario as YAML (`curesim run` on it reproduces the run)",
     [](Content c) -> DatasetValues { return std::string_view(c.resolved_scenario_yaml); }},
};

// In creation order, which changes the file's bytes.
constexpr AttributeLayout kAttributes[] = {
    {"/", "software", ElementType::kString, kAtEveryLevel, "`curesim`",
     [](Content) -> AttributeValue { return kSoftwareName; }},
    {"/", "software_version", ElementType::kString, kAtEveryLevel,
     "the version (`curesim --version`)",
     [](Content) -> AttributeValue { return kSoftwareVersion; }},
    {"/", "git_commit", ElementType::kString, kAtEveryLevel,
     "the commit built, `-dirty` if modified",
     [](Content) -> AttributeValue { return kGitCommit; }},
    {"/", "created", ElementType::kString, kAtEveryLevel, "when the run began, ISO 8601 UTC",
     [](Content c) -> AttributeValue { return c.provenance.created; }},
    {"/", "host", ElementType::kString, kAtEveryLevel, "the machine that ran it",
     [](Content c) -> AttributeValue { return c.provenance.host; }},
    {"/", "seed", ElementType::kInt64, kAtEveryLevel, "the camera-noise seed",
     [](Content c) -> AttributeValue { return c.provenance.seed; }},
    {"/", "command_line", ElementType::kString, kAtEveryLevel, "the command line of the run",
     [](Content c) -> AttributeValue { return c.provenance.command_line; }},
    {"/", "status", ElementType::kString, kAtEveryLevel,
     "`complete` when the source finished at `x_end`, otherwise why not",
     [](Content c) -> AttributeValue { return c.provenance.status; }},
    {"/", "output_level", ElementType::kString, kAtEveryLevel,
     "`full`, `final` or `metrics`: the `output.level` the file was written at, which says "
     "which items it holds (the levels column)",
     [](Content c) -> AttributeValue { return ToString(c.level); }},
    {"/metrics", kEachMetric, ElementType::kFloat64, kAtEveryLevel,
     "`cure_mean`, `cure_rms_deviation`, `cure_max_deviation` (final cure over the cells in "
     "[x_start, x_end], on a panel between the first and last pass, each `setpoint.margin` in), "
     "`process_time`, `energy` (integral of power, J), `peak_temperature`, "
     "`solve_time_median`, `solve_time_max`, `estimate_cure_rms_error`, "
     "`estimate_absorption_rms_error`, `estimate_absorption_max_relative_error`, "
     "`estimate_thermal_gain_error` (final G estimate / true G - 1)",
     nullptr},
};

std::string_view ParentGroup(std::string_view path) {
  const std::size_t slash = path.rfind('/');
  return slash == 0 ? std::string_view("/") : path.substr(0, slash);
}

// "(time, x)", and "(time, [y,] x)" where a panel adds y.
std::string DimsText(Dims dims) {
  if (dims == Dims::kScalar) return "scalar";
  std::string out;
  for (std::string_view name : DimNames(dims)) {
    const bool over_cells = dims == Dims::kX || dims == Dims::kTimeX;
    out += (out.empty() ? "" : ", ") + std::string(name == "x" && over_cells ? "[y,] x" : name);
  }
  return "(" + out + ")";
}

std::string Code(std::string_view text) { return std::string("`").append(text).append("`"); }

std::string LevelsText(LevelSet levels) {
  std::string out;
  for (const config::OutputLevel level : kOutputLevels) {
    if (WrittenAt(levels, level)) out += (out.empty() ? "" : ", ") + std::string(ToString(level));
  }
  return out;
}

std::string TypeText(const DatasetLayout& d) {
  if (!d.camera_frames) return Code(ToString(d.type));
  return Code(ToString(StoredType(d, config::FramePrecision::kFloat64))) + " or " +
         Code(ToString(StoredType(d, config::FramePrecision::kFloat32)));
}

}  // namespace

bool WrittenAt(LevelSet levels, config::OutputLevel level) {
  switch (level) {
    case config::OutputLevel::kFull:
      return (levels & kAtFull) != 0;
    case config::OutputLevel::kFinal:
      return (levels & kAtFinal) != 0;
    case config::OutputLevel::kMetrics:
      return (levels & kAtMetrics) != 0;
  }
  return false;
}

std::string_view ToString(config::OutputLevel level) {
  switch (level) {
    case config::OutputLevel::kFull:
      return "full";
    case config::OutputLevel::kFinal:
      return "final";
    case config::OutputLevel::kMetrics:
      return "metrics";
  }
  return "?";
}

ElementType StoredType(const DatasetLayout& d, config::FramePrecision frames) {
  if (d.camera_frames && frames == config::FramePrecision::kFloat32) return ElementType::kFloat32;
  return d.type;
}

bool GroupWrittenAt(const GroupLayout& group, config::OutputLevel level) {
  if (group.path == "/") return true;
  for (const DatasetLayout& d : kDatasets) {
    if (ParentGroup(d.path) == group.path && WrittenAt(d.levels, level)) return true;
  }
  for (const AttributeLayout& a : kAttributes) {
    if (a.object == group.path && WrittenAt(a.levels, level)) return true;
  }
  return false;
}

std::vector<std::string_view> DimNames(Dims dims, FileForm form) {
  switch (dims) {
    case Dims::kScalar:
      return {};
    case Dims::kX:
      if (form.panel) return {"y", "x"};
      return {"x"};
    case Dims::kXAxis:
      return {"x"};
    case Dims::kY:
      return {"y"};
    case Dims::kTime:
      return {"time"};
    case Dims::kFrameTime:
      return {"frame_time"};
    case Dims::kTimeX: {
      const std::string_view time = form.frames_subsampled ? "frame_time" : "time";
      if (form.panel) return {time, "y", "x"};
      return {time, "x"};
    }
  }
  return {};
}

bool DatasetWritten(const DatasetLayout& d, config::OutputLevel level, FileForm form) {
  return WrittenAt(d.levels, level) && (form.panel || !d.panel_only) &&
         (form.frames_subsampled || !d.subsampled_only);
}

std::string_view ToString(ElementType type) {
  switch (type) {
    case ElementType::kFloat64:
      return "float64";
    case ElementType::kFloat32:
      return "float32";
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
  out += "| dataset | dims | dtype | units | levels | content |\n|---|---|---|---|---|---|\n";
  for (const DatasetLayout& d : kDatasets) {
    out += "| " + Code(d.path) + " | " + DimsText(d.dims) + " | " + TypeText(d) + " | " +
           (d.units.empty() ? "" : Code(d.units)) + " | " + LevelsText(d.levels) +
           (d.panel_only ? "; panels only" : "") +
           (d.subsampled_only ? "; `frame_interval` > 1 only" : "") + " | " +
           std::string(d.content) + " |\n";
  }
  out += "\n| attribute | dtype | levels | content |\n|---|---|---|---|\n";
  for (const AttributeLayout& a : kAttributes) {
    const std::string object(a.object);
    const std::string name = a.name == kEachMetric ? "NAME" : std::string(a.name);
    out += "| " + Code(object + "@" + name) + " | " + Code(ToString(a.type)) + " | " +
           LevelsText(a.levels) + " | " + std::string(a.content) + " |\n";
  }
  return out + "\n" + std::string(kLayoutEndMarker) + "\n";
}

}  // namespace curesim::io
