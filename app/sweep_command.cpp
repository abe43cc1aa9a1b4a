// `curesim sweep SWEEP.yaml [-j N] [-o DIR] [--resume] [--list | --index K | --collect] [-q]`.
//
// Without --list/--index/--collect: every run in a pool of N threads, then DIR/summary.csv.
// `--list` prints `run_id<TAB>curesim run arguments` per run, `--index K` runs run K alone (the
// file the pool would write), `--collect` builds the summary from the files in DIR: together they
// let GNU parallel or a Slurm job array run the sweep (scripts/sweep-parallel.sh, scripts/slurm/).
// Exit codes: 0 every requested run finished; 1 some run failed or was stopped; 2 bad input.
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "curesim/common/text.hpp"
#include "curesim/config/load.hpp"
#include "curesim/config/sweep_file.hpp"
#include "curesim/io/output_target.hpp"
#include "curesim/runner/sweep.hpp"
#include "integer_option.hpp"
#include "provenance.hpp"

namespace curesim::app {
namespace {

// Bounds of the integer options; a run index beyond the sweep's runs is reported with their count.
constexpr std::int64_t kMaxWorkers = 4096;
constexpr std::int64_t kMaxIndex = std::numeric_limits<std::int64_t>::max();

std::atomic<bool> g_sweep_stop_requested{false};
extern "C" void OnSweepStopSignal(int) { g_sweep_stop_requested.store(true); }

struct SweepCommandOptions {
  std::string sweep_path;
  std::optional<std::string> workers;    // decimal, checked by DecimalInteger
  std::optional<std::string> directory;  // `-o ""` is an error, not "use the default"
  bool resume = false;
  bool list = false;
  std::optional<std::string> index;  // decimal, checked by DecimalInteger
  bool collect = false;
  bool quiet = false;
};

// The CPUs this process may run on (a Slurm allocation or taskset narrows them), at least 1.
int AvailableCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) return CPU_COUNT(&set);
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

std::string Fixed(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

// `\rcuresim: sweep NAME: 5/8 runs, 1 failed` on a terminal.
class TerminalProgress {
 public:
  TerminalProgress(const std::string& name, bool enabled) : name_(name), enabled_(enabled) {}

  void Update(const runner::SweepProgress& p) {
    if (!enabled_) return;
    std::fprintf(stderr, "\rcuresim: sweep %s: %zu/%zu runs, %zu failed", name_.c_str(), p.done,
                 p.total, p.failed);
    std::fflush(stderr);
    printed_ = true;
  }

  void Finish() {
    if (printed_) std::fprintf(stderr, "\n");
    printed_ = false;
  }

 private:
  std::string name_;
  bool enabled_;
  bool printed_ = false;
};

// Failed and stopped runs on stderr; returns whether any requested run did not finish.
bool ReportUnfinished(const config::Sweep& sweep,
                      const std::vector<runner::SweepRunOutcome>& outcomes) {
  bool any = false;
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    const auto state = outcomes[i].state;
    if (state == runner::SweepRunState::kFinished ||
        state == runner::SweepRunState::kNotRequested) {
      continue;
    }
    any = true;
    std::cerr << "curesim: " << runner::SweepRunId(sweep, i) << ": " << outcomes[i].status << "\n";
  }
  return any;
}

void PrintSummary(const config::Sweep& sweep, const runner::SweepSummary& summary,
                  const std::string& directory) {
  const std::size_t finished = summary.FinishedCount();
  std::printf("%s/summary.csv: %zu runs, %zu finished, %zu failed, stopped or missing\n",
              directory.c_str(), summary.rows.size(), finished, summary.rows.size() - finished);
  if (sweep.RunsPerPoint() <= 1) return;
  const std::string replicates = sweep.samples_per_point > 1 && sweep.seeds_per_point > 1
                                     ? std::to_string(sweep.samples_per_point) + " samples x " +
                                           std::to_string(sweep.seeds_per_point) + " seeds"
                                 : sweep.samples_per_point > 1
                                     ? std::to_string(sweep.samples_per_point) + " samples"
                                     : std::to_string(sweep.seeds_per_point) + " seeds";
  std::printf("%s/summary-stats.csv: mean +- sample std over %s per point\n", directory.c_str(),
              replicates.c_str());
  for (const runner::ReplicateStats& stats : runner::ComputeReplicateStats(sweep, summary)) {
    std::string line = "  " + runner::SweepRunId(sweep, stats.first_run);
    for (const config::SweepOverride& o : sweep.runs[stats.first_run].overrides) {
      const bool drawn = std::find(sweep.drawn_keys.begin(), sweep.drawn_keys.end(), o.key) !=
                         sweep.drawn_keys.end();
      if (!drawn) line += "  " + o.Assignment();  // a drawn value varies within the point
    }
    line += "  (" + std::to_string(stats.finished) + "/" + std::to_string(stats.runs) + ")";
    for (const char* name : {"cure_rms_deviation", "cure_max_deviation"}) {
      const auto mean = stats.mean.find(name);
      if (mean == stats.mean.end()) continue;
      const auto stddev = stats.stddev.find(name);
      line += std::string("  ") + name + " " + Fixed(mean->second);
      if (stddev != stats.stddev.end() && stddev->second) line += " +- " + Fixed(*stddev->second);
    }
    std::printf("%s\n", line.c_str());
  }
}

// `--list`: one line per run, its id and the `curesim run` arguments that reproduce it.
int ListRuns(const config::Sweep& sweep, const std::string& directory) {
  for (std::size_t i = 0; i < sweep.runs.size(); ++i) {
    std::string line = runner::SweepRunId(sweep, i) + "\t";
    const auto arguments = runner::SweepRunArguments(sweep, i, directory);
    for (std::size_t a = 0; a < arguments.size(); ++a) {
      if (a > 0) line += ' ';
      line += common::ShellQuote(arguments[a]);
    }
    std::cout << line << "\n";
  }
  return kExitOk;
}

// `--collect`: the summary from the run files on disk.
int CollectRuns(const config::Sweep& sweep, const std::string& directory, bool quiet) {
  const runner::SweepSummary summary = runner::CollectSweep(sweep, directory);
  runner::WriteSweepSummary(sweep, summary, directory);
  if (!quiet) PrintSummary(sweep, summary, directory);
  for (std::size_t i = 0; i < summary.rows.size(); ++i) {
    if (!summary.rows[i].finished) {
      std::cerr << "curesim: " << runner::SweepRunId(sweep, i) << ": " << summary.rows[i].status
                << "\n";
    }
  }
  return summary.AllFinished() ? kExitOk : kExitRunFailed;
}

// `--index K`, checked against the sweep's run count.
std::size_t RequestedIndex(const SweepCommandOptions& options, const config::Sweep& sweep) {
  const auto index = static_cast<std::size_t>(*ParseDecimal(*options.index, 0, kMaxIndex));
  if (index >= sweep.runs.size()) {
    throw common::InputError(
        {{options.sweep_path, 0, 0, "--index",
          "= " + std::to_string(index) + " must be < " + std::to_string(sweep.runs.size()) +
              ", the number of runs of the sweep"}});
  }
  return index;
}

// The pool (every run, or run `--index K` alone), then the summary of a whole sweep.
int RunRuns(const SweepCommandOptions& options, const config::Sweep& sweep,
            const std::string& directory) {
  std::optional<std::size_t> index;
  if (options.index) index = RequestedIndex(options, sweep);

  runner::SweepOptions run_options;
  run_options.directory = directory;
  run_options.workers = options.workers
                            ? static_cast<int>(*ParseDecimal(*options.workers, 1, kMaxWorkers))
                            : AvailableCpus();
  run_options.resume = options.resume;
  run_options.host = HostName();
  run_options.clock = UtcNowIso8601;
  TerminalProgress progress(sweep.name, !options.index && isatty(STDERR_FILENO) != 0);
  run_options.on_progress = [&progress](const runner::SweepProgress& p) { progress.Update(p); };

  std::signal(SIGTERM, OnSweepStopSignal);
  std::signal(SIGINT, OnSweepStopSignal);
  const std::vector<std::size_t> indices =
      index ? std::vector<std::size_t>{*index} : std::vector<std::size_t>{};
  const auto outcomes = runner::RunSweep(sweep, indices, run_options, &g_sweep_stop_requested);
  progress.Finish();
  const bool unfinished = ReportUnfinished(sweep, outcomes);

  if (index) {
    const runner::SweepRunOutcome& outcome = outcomes[*index];
    if (!options.quiet && outcome.state == runner::SweepRunState::kFinished) {
      std::printf("%s: %s%s\n", runner::SweepRunPath(sweep, directory, *index).c_str(),
                  outcome.status.c_str(), outcome.skipped ? " (already finished: skipped)" : "");
    }
    return unfinished ? kExitRunFailed : kExitOk;
  }

  const runner::SweepSummary summary = runner::CollectSweep(sweep, directory, &outcomes);
  runner::WriteSweepSummary(sweep, summary, directory);
  if (!options.quiet) PrintSummary(sweep, summary, directory);
  if (g_sweep_stop_requested.load()) std::cerr << "curesim: sweep stopped by a signal\n";
  return unfinished ? kExitRunFailed : kExitOk;
}

int Sweep(const SweepCommandOptions& options) {
  const config::Sweep sweep = config::LoadSweepFile(options.sweep_path);
  const std::string directory = options.directory.value_or("results/" + sweep.name);
  if (options.list) return ListRuns(sweep, directory);
  io::CheckOutputDirectory(directory, "-o");
  if (options.collect) return CollectRuns(sweep, directory, options.quiet);
  return RunRuns(options, sweep, directory);
}

}  // namespace

Command AddSweepCommand(CLI::App& app) {
  auto options = std::make_shared<SweepCommandOptions>();
  CLI::App* sweep = app.add_subcommand("sweep", "run every run of a sweep file; a summary table");
  sweep->add_option("sweep", options->sweep_path, "sweep YAML file")->required();
  sweep->add_option("-j,--jobs", options->workers, "runs at once (default: the available CPUs)")
      ->check(DecimalInteger(1, kMaxWorkers));
  sweep->add_option("-o,--output", options->directory,
                    "directory of the run files and summary.csv (default results/<name>)");
  sweep->add_flag("--resume", options->resume,
                  "skip runs whose file is finished and made from the same scenario");
  CLI::Option* list =
      sweep->add_flag("--list", options->list, "print run_id<TAB>`curesim run` arguments per run");
  CLI::Option* index =
      sweep->add_option("--index", options->index, "run only run K (0-based, as in --list)")
          ->check(DecimalInteger(0, kMaxIndex));
  CLI::Option* collect = sweep->add_flag("--collect", options->collect,
                                         "build summary.csv from the run files in the directory");
  list->excludes(index)->excludes(collect);
  index->excludes(collect);
  sweep->add_flag("-q,--quiet", options->quiet, "print nothing on stdout");
  return {sweep, [options] { return Sweep(*options); }};
}

}  // namespace curesim::app
