// The sweep runner: a pool of threads taking runs off a shared counter, the run files, the
// .status files of runs that left none, and the summary tables built from the directory.
#include "curesim/runner/sweep.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "curesim/common/errors.hpp"
#include "curesim/common/files.hpp"
#include "curesim/common/temporary_files.hpp"
#include "curesim/common/text.hpp"
#include "curesim/config/load.hpp"
#include "curesim/io/output_target.hpp"
#include "curesim/io/run_file.hpp"
#include "curesim/io/run_file_info.hpp"
#include "curesim/loop/closed_loop.hpp"
#include "curesim/loop/metrics.hpp"
#include "curesim/runner/run_scenario.hpp"

namespace curesim::runner {
namespace {

namespace fs = std::filesystem;

// RFC 4180: quoted when it holds a comma, a quote or a line break; quotes doubled.
std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string CsvLine(const std::vector<std::string>& fields) {
  std::string line;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i > 0) line += ',';
    line += CsvField(fields[i]);
  }
  return line + "\n";
}

// A status is one line (the .status file, the summary's cell).
std::string OneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  std::replace(text.begin(), text.end(), '\r', ' ');
  return text;
}

// The status of the run file at `path` when it is finished for `scenario_yaml` (a failed run's
// file is not finished: --resume runs it again).
std::optional<io::RunFileInfo> FinishedRunFile(const std::string& path,
                                               const std::string& scenario_yaml) {
  auto info = io::ReadRunFileInfo(path);
  if (!info || info->scenario_yaml != scenario_yaml || IsFailedStatus(info->status)) {
    return std::nullopt;
  }
  return info;
}

struct RunContext {
  const config::Sweep& sweep;
  const SweepOptions& options;
  const std::atomic<bool>* stop;
};

// A run that left no file: its .status file says why (best effort: the outcome is what counts).
SweepRunOutcome Unfinished(SweepRunState state, const std::string& status,
                           const std::string& status_path) {
  const std::string line = OneLine(status);
  try {
    common::WriteTextAtomically(status_path, line + "\n");
  } catch (const std::exception&) {
  }
  return {state, false, line, ""};
}

SweepRunOutcome RunOne(const RunContext& c, std::size_t index) {
  const config::SweepRun& spec = c.sweep.runs[index];
  const std::string path = SweepRunPath(c.sweep, c.options.directory, index);
  const std::string status_path = SweepStatusPath(c.sweep, c.options.directory, index);
  std::string failure;
  try {
    io::Provenance origin;
    origin.command_line =
        "curesim sweep " + common::ShellQuote(c.sweep.file) + " --index " + std::to_string(index);
    origin.created = c.options.clock ? c.options.clock() : "";
    origin.host = c.options.host;
    const ScenarioRun run = RunAndWrite(spec.scenario, path, origin, c.stop);
    if (run.outcome.reason == loop::EndReason::kStopped) {
      std::ostringstream status;
      status << "stopped: interrupted by a signal at t = " << run.history.time.back() << " s";
      return Unfinished(SweepRunState::kStopped, status.str(), status_path);
    }
    // The run file carries the status from now on, a failed run's too.
    std::error_code ignored;
    fs::remove(status_path, ignored);
    return {run.Failed() ? SweepRunState::kFailed : SweepRunState::kFinished, false, run.Status(),
            run.scenario_yaml};
  } catch (const common::NumericalError& e) {
    failure = std::string("failed: ") + e.what();
  } catch (const std::exception& e) {
    failure = std::string("failed: ") + e.what();
  } catch (...) {
    failure = "failed: unknown error";
  }
  return Unfinished(SweepRunState::kFailed, failure, status_path);
}

// Before any run: the directory and each requested run's file can be written, and none of them
// is the sweep file or its scenario. Throws common::InputError (exit 2).
void CheckSweepOutput(const config::Sweep& sweep, const std::vector<std::size_t>& indices,
                      const std::string& directory) {
  io::CheckOutputDirectory(directory.empty() ? "." : directory, "-o");
  const std::vector<std::string> inputs = {sweep.file, sweep.scenario_path};
  for (const std::size_t i : indices) {
    io::CheckRunFileTarget(SweepRunPath(sweep, directory, i), "-o", inputs);
  }
}

bool IsTimingMetric(const std::string& name) { return name.starts_with("solve_time"); }

std::string OverrideValue(const config::SweepRun& run, const std::string& key) {
  for (const config::SweepOverride& o : run.overrides) {
    if (o.key == key) return o.value;
  }
  return "";
}

}  // namespace

std::string SweepRunId(const config::Sweep& sweep, std::size_t index) {
  const std::size_t last = sweep.runs.empty() ? 0 : sweep.runs.size() - 1;
  const std::size_t width = std::max<std::size_t>(4, std::to_string(last).size());
  std::string digits = std::to_string(index);
  if (digits.size() < width) digits.insert(0, width - digits.size(), '0');
  return "run-" + digits;
}

std::string SweepRunPath(const config::Sweep& sweep, const std::string& directory,
                         std::size_t index) {
  return (fs::path(directory) / (SweepRunId(sweep, index) + ".h5")).string();
}

std::string SweepStatusPath(const config::Sweep& sweep, const std::string& directory,
                            std::size_t index) {
  return (fs::path(directory) / (SweepRunId(sweep, index) + ".status")).string();
}

std::vector<std::string> SweepRunArguments(const config::Sweep& sweep, std::size_t index,
                                           const std::string& directory) {
  const config::SweepRun& run = sweep.runs.at(index);
  std::vector<std::string> arguments = {sweep.scenario_path, "-o",
                                        SweepRunPath(sweep, directory, index)};
  for (const config::SweepOverride& o : run.overrides) {
    arguments.push_back("--set");
    arguments.push_back(o.Assignment());
  }
  arguments.push_back("--seed");
  arguments.push_back(std::to_string(run.seed));
  return arguments;
}

std::vector<SweepRunOutcome> RunSweep(const config::Sweep& sweep, std::vector<std::size_t> indices,
                                      const SweepOptions& options, const std::atomic<bool>* stop) {
  const std::size_t run_count = sweep.runs.size();
  std::vector<SweepRunOutcome> outcomes(run_count,
                                        {SweepRunState::kNotRequested, false, "not requested", ""});
  if (indices.empty()) {
    indices.resize(run_count);
    std::iota(indices.begin(), indices.end(), std::size_t{0});
  }
  for (const std::size_t i : indices) {
    if (i >= run_count) {
      throw std::out_of_range("RunSweep: run " + std::to_string(i) + " of a sweep of " +
                              std::to_string(run_count));
    }
  }

  CheckSweepOutput(sweep, indices, options.directory);
  if (!options.directory.empty()) {
    std::error_code error;
    fs::create_directories(options.directory, error);
    if (error) {
      throw std::runtime_error("cannot create directory '" + options.directory +
                               "': " + error.message());
    }
  }
  common::RemoveStaleTemporaryFiles(options.directory);

  std::mutex progress_mutex;
  std::size_t done = 0;
  std::size_t failed = 0;
  const auto report = [&](std::size_t i) {
    const std::lock_guard<std::mutex> lock(progress_mutex);
    ++done;
    if (outcomes[i].state == SweepRunState::kFailed) ++failed;
    if (options.on_progress) options.on_progress({i, outcomes[i], done, indices.size(), failed});
  };

  std::vector<std::size_t> todo;
  for (const std::size_t i : indices) {
    if (options.resume) {
      std::string yaml = config::ScenarioToYaml(sweep.runs[i].scenario);
      if (const auto info = FinishedRunFile(SweepRunPath(sweep, options.directory, i), yaml)) {
        outcomes[i] = {SweepRunState::kFinished, true, info->status, std::move(yaml)};
        report(i);
        continue;
      }
    }
    outcomes[i] = {SweepRunState::kStopped, false, "stopped: not started", ""};
    todo.push_back(i);
  }

  const RunContext context{sweep, options, stop};
  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    for (;;) {
      if (stop != nullptr && stop->load()) return;
      const std::size_t slot = next.fetch_add(1);
      if (slot >= todo.size()) return;
      const std::size_t i = todo[slot];
      outcomes[i] = RunOne(context, i);
      report(i);
    }
  };
  const std::size_t threads =
      std::min<std::size_t>(static_cast<std::size_t>(std::max(1, options.workers)), todo.size());
  if (threads <= 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(threads);
    for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (std::thread& thread : pool) thread.join();
  }
  return outcomes;
}

bool SweepSummary::AllFinished() const { return FinishedCount() == rows.size(); }

std::size_t SweepSummary::FinishedCount() const {
  return static_cast<std::size_t>(
      std::count_if(rows.begin(), rows.end(), [](const SweepSummaryRow& r) { return r.finished; }));
}

SweepSummary CollectSweep(const config::Sweep& sweep, const std::string& directory,
                          const std::vector<SweepRunOutcome>* outcomes) {
  SweepSummary summary;
  for (const auto& [name, value] : loop::RunMetrics{}.Named()) summary.metric_names.push_back(name);
  std::set<std::string> extra;
  for (std::size_t i = 0; i < sweep.runs.size(); ++i) {
    SweepSummaryRow row;
    const bool known =
        outcomes != nullptr && i < outcomes->size() && !(*outcomes)[i].scenario_yaml.empty();
    const std::string yaml =
        known ? (*outcomes)[i].scenario_yaml : config::ScenarioToYaml(sweep.runs[i].scenario);
    const auto info = io::ReadRunFileInfo(SweepRunPath(sweep, directory, i));
    const bool reported = outcomes != nullptr && i < outcomes->size() &&
                          ((*outcomes)[i].state == SweepRunState::kFailed ||
                           (*outcomes)[i].state == SweepRunState::kStopped);
    if (info && info->scenario_yaml == yaml && IsFailedStatus(info->status)) {
      row.status = info->status;  // a failed run: not finished, its metrics not in the tables
    } else if (info && info->scenario_yaml == yaml) {
      row.finished = true;
      row.status = info->status;
      row.metrics = info->metrics;
      for (const auto& [name, value] : info->metrics) {
        if (std::find(summary.metric_names.begin(), summary.metric_names.end(), name) ==
            summary.metric_names.end()) {
          extra.insert(name);
        }
      }
    } else if (reported) {
      row.status = (*outcomes)[i].status;
    } else if (std::ifstream marker(SweepStatusPath(sweep, directory, i)); marker) {
      std::getline(marker, row.status);
      if (row.status.empty()) row.status = "failed: (empty status file)";
    } else if (info) {
      row.status = "stale: the run file was made from another scenario (rerun with --resume)";
    } else {
      row.status = "missing: no run file";
    }
    summary.rows.push_back(std::move(row));
  }
  summary.metric_names.insert(summary.metric_names.end(), extra.begin(), extra.end());
  return summary;
}

std::string SummaryCsv(const config::Sweep& sweep, const SweepSummary& summary) {
  std::vector<std::string> header = {"run_id"};
  header.insert(header.end(), sweep.override_keys.begin(), sweep.override_keys.end());
  header.push_back("seed");
  header.push_back("status");
  header.insert(header.end(), summary.metric_names.begin(), summary.metric_names.end());
  std::string out = CsvLine(header);
  for (std::size_t i = 0; i < summary.rows.size() && i < sweep.runs.size(); ++i) {
    const config::SweepRun& run = sweep.runs[i];
    const SweepSummaryRow& row = summary.rows[i];
    std::vector<std::string> fields = {SweepRunId(sweep, i)};
    for (const std::string& key : sweep.override_keys) fields.push_back(OverrideValue(run, key));
    fields.push_back(std::to_string(run.seed));
    fields.push_back(row.status);
    for (const std::string& name : summary.metric_names) {
      const auto found = row.metrics.find(name);
      fields.push_back(
          row.finished && found != row.metrics.end() ? common::ShortestText(found->second) : "");
    }
    out += CsvLine(fields);
  }
  return out;
}

double LinearPercentile(std::vector<double> values, double fraction) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double h = static_cast<double>(values.size() - 1) * fraction;
  const auto j = static_cast<std::size_t>(std::floor(h));
  if (j + 1 >= values.size()) return values.back();
  return values[j] + (h - static_cast<double>(j)) * (values[j + 1] - values[j]);
}

std::vector<ReplicateStats> ComputeReplicateStats(const config::Sweep& sweep,
                                                  const SweepSummary& summary) {
  std::vector<ReplicateStats> out;
  const std::size_t per_point = std::max<std::size_t>(1, sweep.RunsPerPoint());
  for (std::size_t first = 0; first + per_point <= summary.rows.size(); first += per_point) {
    ReplicateStats stats{first, per_point, 0, {}, {}, {}};
    for (std::size_t i = first; i < first + per_point; ++i) {
      if (summary.rows[i].finished) ++stats.finished;
    }
    for (const std::string& name : summary.metric_names) {
      if (IsTimingMetric(name)) continue;
      std::vector<double> values;
      for (std::size_t i = first; i < first + per_point; ++i) {
        const SweepSummaryRow& row = summary.rows[i];
        const auto found = row.metrics.find(name);
        if (row.finished && found != row.metrics.end()) values.push_back(found->second);
      }
      if (values.empty()) continue;
      // Shifted by the first value, so that equal values give exactly their value and 0.
      const double shift = values.front();
      const double n = static_cast<double>(values.size());
      double sum = 0.0;
      for (const double v : values) sum += v - shift;
      const double mean_offset = sum / n;
      stats.mean[name] = shift + mean_offset;
      if (values.size() >= 2) {
        double squares = 0.0;
        for (const double v : values) {
          const double d = v - shift - mean_offset;
          squares += d * d;
        }
        stats.stddev[name] = std::sqrt(squares / (n - 1.0));
      } else {
        stats.stddev[name] = std::nullopt;
      }
      stats.percentiles[name] = {LinearPercentile(values, 0.05), LinearPercentile(values, 0.5),
                                 LinearPercentile(values, 0.95)};
    }
    out.push_back(std::move(stats));
  }
  return out;
}

std::string SummaryStatsCsv(const config::Sweep& sweep, const SweepSummary& summary) {
  std::vector<std::string> metrics;
  for (const std::string& name : summary.metric_names) {
    if (!IsTimingMetric(name)) metrics.push_back(name);
  }
  std::vector<std::string> header = {"first_run"};
  header.insert(header.end(), sweep.override_keys.begin(), sweep.override_keys.end());
  header.push_back("runs");
  header.push_back("finished");
  for (const std::string& name : metrics) {
    for (const char* suffix : {"_mean", "_std", "_p5", "_p50", "_p95"}) {
      header.push_back(name + suffix);
    }
  }
  std::string out = CsvLine(header);
  for (const ReplicateStats& stats : ComputeReplicateStats(sweep, summary)) {
    const config::SweepRun& run = sweep.runs[stats.first_run];
    std::vector<std::string> fields = {SweepRunId(sweep, stats.first_run)};
    for (const std::string& key : sweep.override_keys) {
      const bool drawn = std::find(sweep.drawn_keys.begin(), sweep.drawn_keys.end(), key) !=
                         sweep.drawn_keys.end();
      fields.push_back(drawn ? "" : OverrideValue(run, key));
    }
    fields.push_back(std::to_string(stats.runs));
    fields.push_back(std::to_string(stats.finished));
    for (const std::string& name : metrics) {
      const auto mean = stats.mean.find(name);
      const auto stddev = stats.stddev.find(name);
      fields.push_back(mean != stats.mean.end() ? common::ShortestText(mean->second) : "");
      fields.push_back(stddev != stats.stddev.end() && stddev->second
                           ? common::ShortestText(*stddev->second)
                           : "");
      const auto percentiles = stats.percentiles.find(name);
      if (percentiles == stats.percentiles.end()) {
        fields.insert(fields.end(), 3, "");
      } else {
        const MetricPercentiles& p = percentiles->second;
        for (const double value : {p.p5, p.p50, p.p95}) {
          fields.push_back(common::ShortestText(value));
        }
      }
    }
    out += CsvLine(fields);
  }
  return out;
}

void WriteSweepSummary(const config::Sweep& sweep, const SweepSummary& summary,
                       const std::string& directory) {
  std::error_code error;
  fs::create_directories(directory, error);
  if (error) {
    throw std::runtime_error("cannot create directory '" + directory + "': " + error.message());
  }
  common::WriteTextAtomically((fs::path(directory) / "summary.csv").string(),
                              SummaryCsv(sweep, summary));
  if (sweep.RunsPerPoint() > 1) {
    common::WriteTextAtomically((fs::path(directory) / "summary-stats.csv").string(),
                                SummaryStatsCsv(sweep, summary));
  }
}

}  // namespace curesim::runner
