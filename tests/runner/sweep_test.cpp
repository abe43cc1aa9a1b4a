// Sweep files (expansion order, run ids, strict validation with positions) and the sweep runner
// (identical files whatever the number of workers, --resume, failing runs, the collect step).
#include "curesim/runner/sweep.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include "curesim/config/load.hpp"
#include "curesim/config/sweep_file.hpp"
#include "support/command.hpp"
#include "support/config_helpers.hpp"
#include "support/sweep_helpers.hpp"

namespace curesim {
namespace {

namespace fs = std::filesystem;
using config::LoadSweepFile;
using config::Sweep;
using testing::FreshDirectory;
using testing::SweepErrors;
using testing::WriteFile;
using testing::WriteSmallBase;

std::string Value(const config::SweepRun& run, const std::string& key) {
  for (const auto& o : run.overrides) {
    if (o.key == key) return o.value;
  }
  return "<none>";
}

TEST(SweepFile, ExpandsCasesThenGridKeysInFileOrderThenSeedsLastFastest) {
  const fs::path dir = FreshDirectory("sweep-order");
  WriteSmallBase(dir, "0.15");  // within the grid's lower actuator.velocity_max
  WriteFile(dir / "s.yaml",
            "scenario: base.yaml\n"
            "cases:\n"
            "  - {controller.power: 200}\n"
            "  - {controller.power: 250}\n"
            "grid:\n"
            "  setpoint.cure: [0.4, 0.5, 0.6]\n"
            "  actuator.velocity_max: [0.15, 0.2]\n"
            "seeds: [5, 7]\n");
  const Sweep sweep = LoadSweepFile((dir / "s.yaml").string());
  ASSERT_EQ(sweep.runs.size(), 24u);
  EXPECT_EQ(sweep.name, "s");
  EXPECT_EQ(sweep.seeds_per_point, 2u);
  EXPECT_EQ(sweep.override_keys, (std::vector<std::string>{"controller.power", "setpoint.cure",
                                                           "actuator.velocity_max"}));
  const std::vector<std::string> powers = {"200", "250"};
  const std::vector<std::string> cures = {"0.4", "0.5", "0.6"};
  const std::vector<std::string> velocities = {"0.15", "0.2"};
  for (std::size_t k = 0; k < sweep.runs.size(); ++k) {
    SCOPED_TRACE(k);
    const config::SweepRun& run = sweep.runs[k];
    const std::size_t point = k / 2;
    EXPECT_EQ(Value(run, "controller.power"), powers[point / 6]);
    EXPECT_EQ(Value(run, "setpoint.cure"), cures[(point % 6) / 2]);
    EXPECT_EQ(Value(run, "actuator.velocity_max"), velocities[point % 2]);
    EXPECT_EQ(run.seed, k % 2 == 0 ? 5 : 7);
    EXPECT_EQ(run.scenario.seed, run.seed);
    EXPECT_EQ(run.scenario.controller.power, std::stod(powers[point / 6]));
    EXPECT_EQ(run.scenario.setpoint.cure, std::stod(cures[(point % 6) / 2]));
    EXPECT_EQ(run.scenario.actuator.velocity_max, std::stod(velocities[point % 2]));
    EXPECT_EQ(run.overrides.size(), 3u) << "case, then grid keys in file order";
    EXPECT_EQ(run.overrides[0].key, "controller.power");
    EXPECT_EQ(run.overrides[2].key, "actuator.velocity_max");
  }
  EXPECT_EQ(runner::SweepRunId(sweep, 0), "run-0000");
  EXPECT_EQ(runner::SweepRunId(sweep, 23), "run-0023");
  EXPECT_EQ(runner::SweepRunPath(sweep, "out", 7), "out/run-0007.h5");
}

TEST(SweepRunId, ZeroPadsToFourDigitsAndWidensForLargerSweeps) {
  Sweep sweep;
  sweep.runs.resize(8);
  EXPECT_EQ(runner::SweepRunId(sweep, 7), "run-0007");
  sweep.runs.resize(10000);
  EXPECT_EQ(runner::SweepRunId(sweep, 9999), "run-9999");
  sweep.runs.resize(10001);
  EXPECT_EQ(runner::SweepRunId(sweep, 42), "run-00042");
}

TEST(SweepFile, SetAppliesToEveryRunAndSeedsMayBeARange) {
  const fs::path dir = FreshDirectory("sweep-set");
  WriteSmallBase(dir);
  WriteFile(dir / "s.yaml",
            "name: ranged\n"
            "scenario: base.yaml\n"
            "set: {time.t_end: 0.5, setpoint.cure: 0.55}\n"
            "seeds: {first: 3, count: 4}\n");
  const Sweep sweep = LoadSweepFile((dir / "s.yaml").string());
  EXPECT_EQ(sweep.name, "ranged");
  ASSERT_EQ(sweep.runs.size(), 4u);
  EXPECT_EQ(sweep.seeds_per_point, 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(sweep.runs[k].seed, static_cast<std::int64_t>(3 + k));
    EXPECT_EQ(sweep.runs[k].scenario.time.t_end, 0.5);
    EXPECT_EQ(sweep.runs[k].scenario.setpoint.cure, 0.55);
  }
}

TEST(SweepFile, WithoutGridOrSeedsIsOneRunOfTheBaseWithItsSeed) {
  const fs::path dir = FreshDirectory("sweep-one");
  WriteSmallBase(dir);
  WriteFile(dir / "s.yaml", "scenario: base.yaml\n");
  const Sweep sweep = LoadSweepFile((dir / "s.yaml").string());
  ASSERT_EQ(sweep.runs.size(), 1u);
  EXPECT_TRUE(sweep.runs[0].overrides.empty());
  EXPECT_EQ(sweep.runs[0].seed, 1);
  EXPECT_EQ(config::ScenarioToYaml(sweep.runs[0].scenario),
            config::ScenarioToYaml(config::LoadScenarioFile((dir / "base.yaml").string())));
}

TEST(SweepFile, BaseScenarioIsRelativeToTheSweepFile) {
  const fs::path dir = FreshDirectory("sweep-relative");
  fs::create_directories(dir / "sweeps");
  WriteSmallBase(dir);
  WriteFile(dir / "sweeps" / "s.yaml", "scenario: ../base.yaml\n");
  const Sweep sweep = LoadSweepFile((dir / "sweeps" / "s.yaml").string());
  EXPECT_EQ(sweep.scenario_path, (dir / "base.yaml").string());

  const std::string errors = SweepErrors(dir / "sweeps" / "missing.yaml", "scenario: base.yaml\n");
  EXPECT_NE(errors.find("missing.yaml:1:11: scenario = base.yaml: "), std::string::npos) << errors;
  EXPECT_NE(errors.find("cannot open file"), std::string::npos) << errors;
}

TEST(SweepFile, UnknownKeysAreErrorsWithPositionAndTheNearestKey) {
  const fs::path dir = FreshDirectory("sweep-unknown");
  WriteSmallBase(dir);
  const fs::path file = dir / "s.yaml";
  const std::string errors = SweepErrors(file,
                                         "scenario: base.yaml\n"
                                         "gird:\n"
                                         "  setpoint.cure: [0.4]\n"
                                         "seeds: {frist: 1, count: 2}\n");
  EXPECT_NE(errors.find(file.string() + ":2:1: gird: unknown key; did you mean 'grid'?"),
            std::string::npos)
      << errors;
  EXPECT_NE(errors.find(file.string() + ":4:9: seeds.frist: unknown key; did you mean 'first'?"),
            std::string::npos)
      << errors;

  const std::string missing = SweepErrors(file, "grid: {setpoint.cure: [0.4]}\n");
  EXPECT_NE(missing.find("missing key 'scenario'"), std::string::npos) << missing;
  const std::string duplicate = SweepErrors(file, "scenario: base.yaml\nscenario: base.yaml\n");
  EXPECT_NE(duplicate.find(":2:1: scenario: duplicate key; first given at line 1, column 1"),
            std::string::npos)
      << duplicate;
}

TEST(SweepFile, BadGridValueFailsTheWholeSweepAtItsPositionOnce) {
  const fs::path dir = FreshDirectory("sweep-bad-value");
  WriteSmallBase(dir);
  const fs::path file = dir / "s.yaml";
  WriteFile(file,
            "scenario: base.yaml\n"
            "grid:\n"
            "  setpoint.cure: [0.4, 1.5]\n"
            "seeds: [1, 2, 3]\n");
  try {
    LoadSweepFile(file.string());
    FAIL() << "expected an InputError";
  } catch (const common::InputError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u) << e.what() << "\n(one problem, however many runs)";
    EXPECT_EQ(e.diagnostics()[0].Format(),
              file.string() + ":3:24: setpoint.cure = 1.5 must be in [0, 0.99]");
  }
}

TEST(SweepFile, OverrideKeysAreValidatedLikeTheScenarioWithSweepFilePositions) {
  const fs::path dir = FreshDirectory("sweep-bad-key");
  WriteSmallBase(dir);
  const fs::path file = dir / "s.yaml";
  const std::string errors = SweepErrors(file,
                                         "scenario: base.yaml\n"
                                         "set:\n"
                                         "  setpoint.cuer: 0.5\n"
                                         "cases:\n"
                                         "  - {actuator.velocity_max: -1}\n"
                                         "  - {actuator.velocity_min: 0.3}\n");
  EXPECT_NE(errors.find(file.string() + ":3:12: setpoint.cuer: unknown key; did you mean 'cure'?"),
            std::string::npos)
      << errors;
  EXPECT_NE(errors.find(file.string() + ":5:29: actuator.velocity_max = -1 must be > 0"),
            std::string::npos)
      << errors;
  // A cross-field rule, at the value that breaks it.
  EXPECT_NE(errors.find(file.string() +
                        ":6:29: actuator.velocity_min = 0.3 must be <= actuator.velocity_max"),
            std::string::npos)
      << errors;
}

TEST(SweepFile, RejectsSeedAndOutputOverridesAndKeysGivenTwice) {
  const fs::path dir = FreshDirectory("sweep-reject");
  WriteSmallBase(dir);
  const fs::path file = dir / "s.yaml";
  const std::string errors = SweepErrors(file,
                                         "scenario: base.yaml\n"
                                         "set: {seed: 3, setpoint.cure: 0.5}\n"
                                         "grid:\n"
                                         "  output.path: [a.h5]\n"
                                         "  setpoint.cure: [0.4, 0.6]\n");
  EXPECT_NE(errors.find(":2:7: set: 'seed': the seed of each run is given by 'seeds'"),
            std::string::npos)
      << errors;
  EXPECT_NE(errors.find(":4:3: grid: 'output.path': each run's file is DIR/<run id>.h5"),
            std::string::npos)
      << errors;
  EXPECT_NE(errors.find(":5:3: grid: 'setpoint.cure' is also given in set at line 2, column 16"),
            std::string::npos)
      << errors;
}

TEST(SweepFile, RejectsEmptyListsScalarGridValuesAndDuplicateSeeds) {
  const fs::path dir = FreshDirectory("sweep-shapes");
  WriteSmallBase(dir);
  const fs::path file = dir / "s.yaml";
  const std::string errors = SweepErrors(file,
                                         "scenario: base.yaml\n"
                                         "grid:\n"
                                         "  setpoint.cure: 0.5\n"
                                         "  actuator.velocity_max: []\n"
                                         "cases: []\n"
                                         "seeds: [1, 2, 1, -4]\n");
  EXPECT_NE(errors.find(":3:18: grid: 'setpoint.cure': expected a list of values, got '0.5'"),
            std::string::npos)
      << errors;
  EXPECT_NE(errors.find(":4:26: grid: 'actuator.velocity_max': the list of values is empty"),
            std::string::npos)
      << errors;
  EXPECT_NE(errors.find(":5:8: cases: the list of cases is empty"), std::string::npos) << errors;
  EXPECT_NE(errors.find(":6:15: seeds[2] = 1 is a duplicate; first given at line 6, column 9"),
            std::string::npos)
      << errors;
  EXPECT_NE(errors.find(":6:18: seeds[3] = -4 must be >= 0"), std::string::npos) << errors;
}

// The value text of each override, as `curesim run --set KEY=VALUE` (--list) passes it, gives
// the same resolved scenario as the sweep file: numbers, lists, tables, quoted strings.
TEST(SweepFile, OverrideTextsReproduceEachResolvedScenarioThroughSet) {
  const fs::path dir = FreshDirectory("sweep-texts");
  const fs::path base = WriteSmallBase(dir);
  WriteFile(dir / "s.yaml",
            "scenario: base.yaml\n"
            "set:\n"
            "  name: \"two words, 'quoted'\"\n"
            "grid:\n"
            "  target.absorption:\n"
            "    - {x: [0.0, 1.4], eta: [1.0, 0.5]}\n"
            "    - 0.8\n"
            "    - x: [0.0, 0.7, 1.4]\n"
            "      eta: [1, 0.6, 1]\n"
            "  material.bleaching: [true, false]\n"
            "  controller.horizon: [{prediction: 8, control: 6}, {prediction: 12, control: 4}]\n"
            "seeds: [2]\n");
  const Sweep sweep = LoadSweepFile((dir / "s.yaml").string());
  ASSERT_EQ(sweep.runs.size(), 12u);
  EXPECT_EQ(sweep.runs[0].overrides[1].value, "{x: [0.0, 1.4], eta: [1.0, 0.5]}");
  EXPECT_EQ(sweep.runs[0].overrides[0].value, "\"two words, 'quoted'\"");
  for (const config::SweepRun& run : sweep.runs) {
    std::vector<config::Override> overrides;
    for (const auto& o : run.overrides) overrides.push_back({o.Assignment()});
    overrides.push_back({"seed=" + std::to_string(run.seed)});
    try {
      const config::Scenario direct = config::LoadScenarioFile(base.string(), overrides);
      EXPECT_EQ(config::ScenarioToYaml(direct), config::ScenarioToYaml(run.scenario));
    } catch (const common::InputError& e) {
      ADD_FAILURE() << e.what();
    }
  }
}

TEST(SweepFile, ShippedExampleSweepsValidate) {
  const Sweep grid = LoadSweepFile(testing::SourcePath("scenarios/sweeps/setpoint-velocity.yaml"));
  EXPECT_EQ(grid.runs.size(), 8u);
  EXPECT_EQ(grid.override_keys,
            (std::vector<std::string>{"setpoint.cure", "actuator.velocity_max"}));
  const Sweep seeds =
      LoadSweepFile(testing::SourcePath("scenarios/sweeps/uneven-noise-seeds.yaml"));
  EXPECT_EQ(seeds.runs.size(), 8u);
  EXPECT_EQ(seeds.seeds_per_point, 8u);
  for (std::size_t k = 0; k < seeds.runs.size(); ++k) {
    EXPECT_EQ(seeds.runs[k].seed, static_cast<std::int64_t>(k + 1));
  }
  for (const auto& entry : fs::directory_iterator(testing::SourcePath("scenarios/sweeps"))) {
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW(LoadSweepFile(entry.path().string()));
  }
}

// ---------------------------------------------------------------------------------------------
// Running

// 2 set points x 2 seeds of the small base.
Sweep FourRuns(const fs::path& dir, const std::string& cures = "[0.4, 0.6]",
               const std::string& extra = "") {
  WriteSmallBase(dir);
  WriteFile(dir / "s.yaml",
            "scenario: base.yaml\ngrid:\n  setpoint.cure: " + cures + "\nseeds: [1, 2]\n" + extra);
  return LoadSweepFile((dir / "s.yaml").string());
}

runner::SweepOptions Options(const fs::path& directory, int workers = 1, bool resume = false) {
  runner::SweepOptions options;
  options.directory = directory.string();
  options.workers = workers;
  options.resume = resume;
  options.host = "test";
  return options;
}

TEST(Sweep, OneAndTwoWorkersWriteIdenticalFiles) {
  const fs::path dir = FreshDirectory("sweep-workers");
  const Sweep sweep = FourRuns(dir);
  const auto one = runner::RunSweep(sweep, {}, Options(dir / "j1", 1));
  const auto two = runner::RunSweep(sweep, {}, Options(dir / "j2", 2));
  for (std::size_t k = 0; k < sweep.runs.size(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(one[k].state, runner::SweepRunState::kFinished) << one[k].status;
    EXPECT_EQ(two[k].state, runner::SweepRunState::kFinished) << two[k].status;
    EXPECT_EQ(testing::RunFileDifferences(runner::SweepRunPath(sweep, (dir / "j1").string(), k),
                                          runner::SweepRunPath(sweep, (dir / "j2").string(), k)),
              "");
  }
  const support::H5Reader file(runner::SweepRunPath(sweep, (dir / "j2").string(), 3));
  EXPECT_EQ(file.ReadStringAttribute("/", "command_line"),
            "curesim sweep " + (dir / "s.yaml").string() + " --index 3");
  EXPECT_EQ(file.ReadInt64Attribute("/", "seed"), 2);
  EXPECT_EQ(file.ReadStringDataset("/input/scenario"),
            config::ScenarioToYaml(sweep.runs[3].scenario));
}

TEST(Sweep, ResumeSkipsFinishedRunsAndRerunsRunsWhoseScenarioChanged) {
  const fs::path dir = FreshDirectory("sweep-resume");
  const fs::path out = dir / "out";
  const Sweep sweep = FourRuns(dir);
  for (const auto& o : runner::RunSweep(sweep, {}, Options(out))) {
    ASSERT_EQ(o.state, runner::SweepRunState::kFinished) << o.status;
    EXPECT_FALSE(o.skipped);
  }
  for (const auto& o : runner::RunSweep(sweep, {}, Options(out, 2, true))) {
    EXPECT_EQ(o.state, runner::SweepRunState::kFinished);
    EXPECT_TRUE(o.skipped);
  }

  // The second set point changes (runs 2 and 3), and run 0's file is gone.
  const Sweep changed = FourRuns(dir, "[0.4, 0.65]");
  fs::remove(runner::SweepRunPath(changed, out.string(), 0));
  const auto outcomes = runner::RunSweep(changed, {}, Options(out, 2, true));
  EXPECT_FALSE(outcomes[0].skipped);
  EXPECT_TRUE(outcomes[1].skipped);
  EXPECT_FALSE(outcomes[2].skipped);
  EXPECT_FALSE(outcomes[3].skipped);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(outcomes[k].state, runner::SweepRunState::kFinished);
    const support::H5Reader file(runner::SweepRunPath(changed, out.string(), k));
    EXPECT_EQ(file.ReadStringDataset("/input/scenario"),
              config::ScenarioToYaml(changed.runs[k].scenario));
  }
}

// A case whose film has no heat capacity to speak of: its temperature overflows at once.
constexpr const char* kDivergingCase =
    "cases:\n"
    "  - {}\n"
    "  - {material.heat_capacity: 1.0e-300, material.conductivity: 0, material.heat_loss: 0}\n";

TEST(Sweep, FailingRunIsRecordedAndTheOtherRunsFinish) {
  const fs::path dir = FreshDirectory("sweep-failing");
  const fs::path out = dir / "out";
  const Sweep sweep = FourRuns(dir, "[0.5]", kDivergingCase);
  ASSERT_EQ(sweep.runs.size(), 4u);
  const auto outcomes = runner::RunSweep(sweep, {}, Options(out, 2));
  for (std::size_t k = 0; k < 4; ++k) {
    SCOPED_TRACE(k);
    const bool diverges = k >= 2;
    EXPECT_EQ(outcomes[k].state,
              diverges ? runner::SweepRunState::kFailed : runner::SweepRunState::kFinished);
    EXPECT_EQ(fs::exists(runner::SweepRunPath(sweep, out.string(), k)), !diverges);
    EXPECT_EQ(fs::exists(runner::SweepStatusPath(sweep, out.string(), k)), diverges);
    if (diverges) {
      EXPECT_TRUE(outcomes[k].status.starts_with("failed: non-finite temperature at t = "))
          << outcomes[k].status;
      EXPECT_EQ(testing::ReadFile(runner::SweepStatusPath(sweep, out.string(), k)),
                outcomes[k].status + "\n");
    }
  }
  for (const auto& entry : fs::directory_iterator(out)) {
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
  }

  const runner::SweepSummary summary = runner::CollectSweep(sweep, out.string(), &outcomes);
  EXPECT_EQ(summary.FinishedCount(), 2u);
  EXPECT_EQ(summary.rows[2].status, outcomes[2].status);
  const std::string csv = runner::SummaryCsv(sweep, summary);
  EXPECT_NE(csv.find("run-0002,1.0e-300,0,0,0.5,1,\"failed: non-finite temperature at t = "),
            std::string::npos)
      << csv;
}

TEST(Sweep, CollectFromTheDirectoryGivesThePoolsSummary) {
  const fs::path dir = FreshDirectory("sweep-collect");
  const fs::path out = dir / "out";
  const Sweep sweep = FourRuns(dir, "[0.5]", kDivergingCase);
  const auto outcomes = runner::RunSweep(sweep, {}, Options(out, 2));
  const runner::SweepSummary pool = runner::CollectSweep(sweep, out.string(), &outcomes);
  const runner::SweepSummary collected = runner::CollectSweep(sweep, out.string());
  EXPECT_EQ(runner::SummaryCsv(sweep, collected), runner::SummaryCsv(sweep, pool));
  EXPECT_EQ(runner::SummaryStatsCsv(sweep, collected), runner::SummaryStatsCsv(sweep, pool));

  // Run by run, as GNU parallel or a Slurm array would, into another directory.
  const fs::path by_index = dir / "by-index";
  for (std::size_t k = 0; k < sweep.runs.size(); ++k) {
    runner::RunSweep(sweep, {k}, Options(by_index));
  }
  EXPECT_EQ(testing::CsvWithoutTiming(
                runner::SummaryCsv(sweep, runner::CollectSweep(sweep, by_index.string()))),
            testing::CsvWithoutTiming(runner::SummaryCsv(sweep, pool)));

  // A directory with nothing in it: every run missing.
  const runner::SweepSummary empty = runner::CollectSweep(sweep, (dir / "nothing").string());
  EXPECT_EQ(empty.FinishedCount(), 0u);
  EXPECT_EQ(empty.rows[0].status, "missing: no run file");
}

TEST(Sweep, StopRequestedBeforeTheStartRunsNothing) {
  const fs::path dir = FreshDirectory("sweep-stop");
  const Sweep sweep = FourRuns(dir);
  const std::atomic<bool> stop{true};
  const auto outcomes = runner::RunSweep(sweep, {}, Options(dir / "out", 2), &stop);
  for (const auto& o : outcomes) {
    EXPECT_EQ(o.state, runner::SweepRunState::kStopped);
    EXPECT_EQ(o.status, "stopped: not started");
  }
  EXPECT_TRUE(fs::is_empty(dir / "out"));
}

TEST(Sweep, RunsOnlyTheRequestedIndices) {
  const fs::path dir = FreshDirectory("sweep-indices");
  const Sweep sweep = FourRuns(dir);
  const auto outcomes = runner::RunSweep(sweep, {2}, Options(dir / "out"));
  EXPECT_EQ(outcomes[2].state, runner::SweepRunState::kFinished);
  for (std::size_t k : {0u, 1u, 3u}) {
    EXPECT_EQ(outcomes[k].state, runner::SweepRunState::kNotRequested);
    EXPECT_FALSE(fs::exists(runner::SweepRunPath(sweep, (dir / "out").string(), k)));
  }
  EXPECT_THROW(runner::RunSweep(sweep, {4}, Options(dir / "out")), std::out_of_range);
}

TEST(ReplicateStats, MeanStandardDeviationAndPercentilesOverTheSeedsOfEachPoint) {
  Sweep sweep;
  sweep.runs.resize(6);
  sweep.seeds_per_point = 3;
  runner::SweepSummary summary;
  summary.metric_names = {"cure_rms_deviation", "solve_time_max"};
  const double values[] = {1.0, 2.0, 3.0, 0.25, 0.0, 0.0};
  for (int k = 0; k < 6; ++k) {
    runner::SweepSummaryRow row;
    row.finished = k != 4 && k != 5;  // the second point has one finished run
    row.status = row.finished ? "complete" : "failed: x";
    if (row.finished) row.metrics = {{"cure_rms_deviation", values[k]}, {"solve_time_max", 1.0}};
    summary.rows.push_back(row);
  }
  const auto stats = runner::ComputeReplicateStats(sweep, summary);
  ASSERT_EQ(stats.size(), 2u);
  EXPECT_EQ(stats[0].finished, 3u);
  EXPECT_DOUBLE_EQ(stats[0].mean.at("cure_rms_deviation"), 2.0);
  EXPECT_DOUBLE_EQ(*stats[0].stddev.at("cure_rms_deviation"), 1.0);
  EXPECT_DOUBLE_EQ(stats[0].percentiles.at("cure_rms_deviation").p5, 1.1);
  EXPECT_EQ(stats[0].percentiles.at("cure_rms_deviation").p50, 2.0);
  EXPECT_DOUBLE_EQ(stats[0].percentiles.at("cure_rms_deviation").p95, 2.9);
  EXPECT_EQ(stats[0].mean.count("solve_time_max"), 0u) << "wall-clock timing is not a result";
  EXPECT_EQ(stats[1].finished, 1u);
  EXPECT_EQ(stats[1].mean.at("cure_rms_deviation"), 0.25);
  EXPECT_FALSE(stats[1].stddev.at("cure_rms_deviation").has_value());
  EXPECT_EQ(runner::SummaryStatsCsv(sweep, summary),
            "first_run,runs,finished,cure_rms_deviation_mean,cure_rms_deviation_std,"
            "cure_rms_deviation_p5,cure_rms_deviation_p50,cure_rms_deviation_p95\n"
            "run-0000,3,3,2,1,1.1,2,2.9\n"
            "run-0003,3,1,0.25,,0.25,0.25,0.25\n");
}

}  // namespace
}  // namespace curesim
