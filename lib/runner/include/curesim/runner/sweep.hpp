#pragma once
// Running a sweep (config/sweep_file.hpp): every run of the sweep through RunScenario, in a pool
// of worker threads, one run file per run, and the summary table of all runs.
//
// Files in the sweep's directory DIR:
//   DIR/<run id>.h5       the run file (io::WriteRunFile: written under a temporary name, renamed
//                         when complete), exactly what `curesim run` writes for that run
//   DIR/<run id>.status   one line, for a run that left no run file: `failed: why` or
//                         `stopped: ...`; removed when the run later succeeds
//   DIR/summary.csv       one row per run (SummaryCsv)
//   DIR/summary-stats.csv mean, standard deviation and percentiles over the replicates (samples
//                         x seeds) of each point, when a point has more than one run
//                         (SummaryStatsCsv)
//
// A run is *finished* when DIR/<run id>.h5 is a readable run file whose /input/scenario is the
// run's resolved scenario and whose status is not `failed: ...` (`complete`, or `incomplete` when
// t_end came first); `--resume` skips finished runs. A run whose controller failed
// (ScenarioRun::Failed) leaves its run file, whose status says why, and counts as failed. The
// summary is built from the files on disk, so the in-process pool, `curesim sweep --index K` jobs
// (GNU parallel, a Slurm job array) followed by the collect step, and any mix of them give the
// same summary.csv.
//
// Determinism: a run's datasets depend only on its resolved scenario, never on the worker thread
// or on how many run at once, so -j1, -jN and --index K write identical datasets. The provenance
// of a sweep's run file: `command_line` is `curesim sweep SWEEP --index K` (how to redo exactly
// that file, independent of -j and -o), `created` and `host` are the real time and machine.

#include <atomic>
#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "curesim/config/sweep_file.hpp"

namespace curesim::runner {

// `run-0007`: the run's index, zero-padded to 4 digits (more when the sweep has over 10000 runs).
std::string SweepRunId(const config::Sweep& sweep, std::size_t index);

// DIR/<run id>.h5 and DIR/<run id>.status.
std::string SweepRunPath(const config::Sweep& sweep, const std::string& directory,
                         std::size_t index);
std::string SweepStatusPath(const config::Sweep& sweep, const std::string& directory,
                            std::size_t index);

// The arguments of `curesim run` that reproduce run `index` into `directory`: the base scenario,
// `-o DIR/<run id>.h5`, one `--set KEY=VALUE` per override, `--seed N`.
std::vector<std::string> SweepRunArguments(const config::Sweep& sweep, std::size_t index,
                                           const std::string& directory);

enum class SweepRunState {
  kFinished,      // the run file is there (written now, or found by --resume)
  kFailed,        // non-finite state or I/O failure (no run file written), or the controller
                  // failed (ScenarioRun::Failed: the run file says so)
  kStopped,       // a stop request ended the run, or came before it started: no run file written
  kNotRequested,  // not among the indices RunSweep was asked for
};

struct SweepRunOutcome {
  SweepRunState state = SweepRunState::kStopped;
  bool skipped = false;  // --resume found the run finished and did not run it
  std::string status;    // the run file's status, or `failed: why`, `stopped: ...`
  // The resolved scenario as the run file holds it (config::ScenarioToYaml), when the pool wrote
  // or found the file; empty otherwise. CollectSweep compares it with the file's instead of
  // emitting it again, which took a fifth of the collect.
  std::string scenario_yaml;
};

struct SweepProgress {
  std::size_t index;  // the run that just ended
  const SweepRunOutcome& outcome;
  std::size_t done;   // runs ended so far, skipped ones included
  std::size_t total;  // runs requested
  std::size_t failed;
};

struct SweepOptions {
  std::string directory;               // DIR
  int workers = 1;                     // threads running runs at once
  bool resume = false;                 // skip finished runs
  std::string host;                    // provenance `host` of the run files
  std::function<std::string()> clock;  // provenance `created` (ISO 8601 UTC); empty: ""
  // Called after each run ends (skipped runs included), one call at a time, from the thread that
  // ran it.
  std::function<void(const SweepProgress&)> on_progress;
};

// Runs the runs `indices` of the sweep (all runs when empty; each must be < the run count) and
// returns one outcome per run of the sweep. A failing run is recorded (its .status file) and the
// others go on. When `stop` becomes true no further run starts, and the running ones end at their
// next control step without writing their file. Run files are never deleted: a run that fails or
// is stopped leaves whatever file an earlier attempt wrote.
std::vector<SweepRunOutcome> RunSweep(const config::Sweep& sweep, std::vector<std::size_t> indices,
                                      const SweepOptions& options,
                                      const std::atomic<bool>* stop = nullptr);

struct SweepSummaryRow {
  std::string status;  // the run file's status, `failed: ...`, `stopped: ...`, `missing: ...`
  bool finished = false;
  std::map<std::string, double> metrics;  // of a finished run
};

struct SweepSummary {
  std::vector<std::string> metric_names;  // the columns: RunMetrics' names, then any others found
  std::vector<SweepSummaryRow> rows;      // one per run, in run order

  bool AllFinished() const;
  std::size_t FinishedCount() const;
};

// The summary from DIR (the collect step). Each run's status and metrics, the first that applies:
// its run file when finished (status and /metrics from the file); its failed or stopped outcome in
// `outcomes` (what RunSweep of this process saw; optional); its .status file; `stale: ...` when the
// run file there was made from another scenario; `missing: no run file`. So the pool's summary
// (with outcomes) and a later collect give the same table, except that runs an interrupted pool
// never started read `stopped: not started` in the first and `missing: no run file` in the second.
SweepSummary CollectSweep(const config::Sweep& sweep, const std::string& directory,
                          const std::vector<SweepRunOutcome>* outcomes = nullptr);

// summary.csv: `run_id`, one column per override key (empty where a run does not set it), `seed`,
// `status`, then the metrics (empty unless finished). RFC 4180 quoting; numbers in shortest
// round-trip form.
std::string SummaryCsv(const config::Sweep& sweep, const SweepSummary& summary);

// The percentile `fraction` (in [0, 1]) of `values` by linear interpolation between
// the order statistics x_(0) <= ... <= x_(n-1): with h = (n - 1) fraction and j = floor(h),
//   P = x_(j) + (h - j) (x_(j+1) - x_(j))
// (Hyndman and Fan's type 7, numpy.percentile's default "linear"; P = x_(n-1) at fraction 1).
// [1, 2, 3, 4]: 1.15 at 0.05, 2.5 at 0.5, 3.85 at 0.95.
double LinearPercentile(std::vector<double> values, double fraction);  // NaN when empty

// The 5th, 50th and 95th percentiles (LinearPercentile) of one metric over a point's replicates.
struct MetricPercentiles {
  double p5 = 0.0;
  double p50 = 0.0;
  double p95 = 0.0;
};

// Mean, sample standard deviation and percentiles over the replicates of each point of cases x
// grid (its Sweep::RunsPerPoint() runs: samples x seeds), for every metric except the wall-clock
// solve times.
struct ReplicateStats {
  std::size_t first_run;  // index of the point's first run
  std::size_t runs;       // Sweep::RunsPerPoint()
  std::size_t finished;   // of them, the finished ones the statistics are over
  std::map<std::string, double> mean;
  std::map<std::string, std::optional<double>> stddev;  // none with fewer than 2 finished
  std::map<std::string, MetricPercentiles> percentiles;
};
std::vector<ReplicateStats> ComputeReplicateStats(const config::Sweep& sweep,
                                                  const SweepSummary& summary);

// summary-stats.csv: `first_run` (a run id), the override columns (the point's values; empty for
// the drawn keys, which vary within a point), `runs`, `finished`, then `<metric>_mean`,
// `<metric>_std`, `<metric>_p5`, `<metric>_p50`, `<metric>_p95` for each metric of
// ComputeReplicateStats (empty when no run of the point finished; `_std` with fewer than two).
std::string SummaryStatsCsv(const config::Sweep& sweep, const SweepSummary& summary);

// Writes DIR/summary.csv and, when the sweep has replicates (RunsPerPoint() > 1),
// DIR/summary-stats.csv, each atomically. Throws std::runtime_error naming the file.
void WriteSweepSummary(const config::Sweep& sweep, const SweepSummary& summary,
                       const std::string& directory);

}  // namespace curesim::runner
