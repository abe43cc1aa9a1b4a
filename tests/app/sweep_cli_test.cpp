// `curesim sweep` end to end: exit codes, --list / --index / --collect consistency with the pool
// and with `curesim run`, bad input, failing runs, SIGTERM.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "support/command.hpp"
#include "support/sweep_helpers.hpp"

namespace curesim {
namespace {

namespace fs = std::filesystem;
using testing::FreshDirectory;
using testing::ReadFile;
using testing::RunCuresim;
using testing::WriteFile;
using testing::WriteSmallBase;

std::string Quoted(const fs::path& path) {
  std::string out = "'";
  out += path.string();
  out += '\'';
  return out;
}

// 2 set points x 2 seeds of the small base: s.yaml in `dir`.
fs::path WriteFourRunSweep(const fs::path& dir, const std::string& extra = "") {
  WriteSmallBase(dir);
  const fs::path sweep = dir / "s.yaml";
  WriteFile(sweep,
            "name: four\nscenario: base.yaml\ngrid:\n  setpoint.cure: [0.4, 0.6]\n"
            "seeds: [1, 2]\n" +
                extra);
  return sweep;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(SweepCli, ListPrintsRunIdsAndTheCuresimRunArgumentsOfEachRun) {
  const fs::path dir = FreshDirectory("sweep-cli-list");
  const fs::path sweep = WriteFourRunSweep(dir);
  const auto r = RunCuresim("sweep " + Quoted(sweep) + " --list", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 4u) << r.out;
  EXPECT_EQ(lines[3], "run-0003\t" + (dir / "base.yaml").string() +
                          " -o results/four/run-0003.h5 --set setpoint.cure=0.6 --seed 2");
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_FALSE(fs::exists(dir / "results")) << "--list runs nothing";

  // Each line, given to `curesim run`, writes what `curesim sweep --index K` writes.
  const auto listed =
      RunCuresim("sweep " + Quoted(sweep) + " -o " + Quoted(dir / "by-run") + " --list", dir);
  const std::string line = Lines(listed.out).at(1);
  const std::string arguments = line.substr(line.find('\t') + 1);
  const auto run = RunCuresim("run " + arguments + " --quiet", dir);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto index = RunCuresim(
      "sweep " + Quoted(sweep) + " -o " + Quoted(dir / "by-index") + " --index 1 --quiet", dir);
  ASSERT_EQ(index.exit_code, 0) << index.err;
  EXPECT_TRUE(index.out.empty()) << index.out;
  EXPECT_EQ(testing::RunFileDifferences((dir / "by-run" / "run-0001.h5").string(),
                                        (dir / "by-index" / "run-0001.h5").string(),
                                        /*with_command_line=*/false),
            "");
  EXPECT_FALSE(fs::exists(dir / "by-index" / "run-0000.h5"));
  EXPECT_FALSE(fs::exists(dir / "by-index" / "summary.csv")) << "--index builds no summary";
}

TEST(SweepCli, PoolIndexJobsAndCollectGiveTheSameFilesAndSummary) {
  const fs::path dir = FreshDirectory("sweep-cli-pool");
  const fs::path sweep = WriteFourRunSweep(dir);
  const fs::path pool = dir / "pool";
  const auto r = RunCuresim("sweep " + Quoted(sweep) + " -j 2 -o " + Quoted(pool), dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find(pool.string() + "/summary.csv: 4 runs, 4 finished"), std::string::npos)
      << r.out;
  EXPECT_TRUE(r.err.empty()) << "no progress when stderr is not a terminal: " << r.err;
  const std::string pool_summary = ReadFile(pool / "summary.csv");
  const auto header = Lines(pool_summary).at(0);
  EXPECT_TRUE(header.starts_with("run_id,setpoint.cure,seed,status,cure_max_deviation,")) << header;
  EXPECT_EQ(Lines(pool_summary).size(), 5u);
  EXPECT_TRUE(fs::exists(pool / "summary-stats.csv")) << "two seeds per point";

  // --collect on the pool's directory rebuilds the same bytes.
  fs::remove(pool / "summary.csv");
  const auto collect =
      RunCuresim("sweep " + Quoted(sweep) + " -o " + Quoted(pool) + " --collect", dir);
  EXPECT_EQ(collect.exit_code, 0) << collect.err;
  EXPECT_EQ(ReadFile(pool / "summary.csv"), pool_summary);

  // One process per run, then --collect: the same files and summary (timing aside).
  const fs::path jobs = dir / "jobs";
  for (int k = 3; k >= 0; --k) {
    const auto job = RunCuresim(
        "sweep " + Quoted(sweep) + " -o " + Quoted(jobs) + " --index " + std::to_string(k), dir);
    ASSERT_EQ(job.exit_code, 0) << job.err;
    EXPECT_NE(job.out.find("run-000" + std::to_string(k) + ".h5: "), std::string::npos);
  }
  ASSERT_EQ(
      RunCuresim("sweep " + Quoted(sweep) + " -o " + Quoted(jobs) + " --collect -q", dir).exit_code,
      0);
  EXPECT_EQ(testing::CsvWithoutTiming(ReadFile(jobs / "summary.csv")),
            testing::CsvWithoutTiming(pool_summary));
  EXPECT_EQ(ReadFile(jobs / "summary-stats.csv"), ReadFile(pool / "summary-stats.csv"));
  for (int k = 0; k < 4; ++k) {
    const std::string name = "run-000" + std::to_string(k) + ".h5";
    EXPECT_EQ(testing::RunFileDifferences((pool / name).string(), (jobs / name).string()), "")
        << name;
  }

  // --resume with everything finished runs nothing and keeps the files.
  const auto before = fs::last_write_time(pool / "run-0002.h5");
  const auto resumed =
      RunCuresim("sweep " + Quoted(sweep) + " -o " + Quoted(pool) + " --resume", dir);
  EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(fs::last_write_time(pool / "run-0002.h5"), before);
  EXPECT_EQ(ReadFile(pool / "summary.csv"), pool_summary);
}

TEST(SweepCli, DefaultDirectoryIsResultsSlashTheSweepName) {
  const fs::path dir = FreshDirectory("sweep-cli-default");
  const fs::path sweep = WriteFourRunSweep(dir);
  const std::string command = "cd " + Quoted(dir) + " && " + CURESIM_EXECUTABLE + " sweep " +
                              Quoted(sweep) + " -j 2 -q > out.txt 2> err.txt";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << ReadFile(dir / "err.txt");
  for (int k = 0; k < 4; ++k) {
    EXPECT_TRUE(fs::exists(dir / "results" / "four" / ("run-000" + std::to_string(k) + ".h5")));
  }
  EXPECT_TRUE(fs::exists(dir / "results" / "four" / "summary.csv"));
  EXPECT_TRUE(ReadFile(dir / "out.txt").empty()) << "--quiet";
}

TEST(SweepCli, BadGridValueExitsTwoWithItsPositionAndRunsNothing) {
  const fs::path dir = FreshDirectory("sweep-cli-bad");
  WriteSmallBase(dir);
  const fs::path sweep = dir / "s.yaml";
  WriteFile(sweep, "scenario: base.yaml\ngrid:\n  setpoint.cure: [0.4, 0.5, 1.5]\n");
  const fs::path out = dir / "out";
  const auto r = RunCuresim("sweep " + Quoted(sweep) + " -o " + Quoted(out), dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "curesim: " + sweep.string() + ":3:29: setpoint.cure = 1.5 must be in [0, 0.99]\n");
  EXPECT_FALSE(fs::exists(out)) << "no run starts when any run is invalid";

  WriteFile(sweep, "scenario: base.yaml\ngird: {setpoint.cure: [0.4]}\n");
  const auto unknown = RunCuresim("sweep " + Quoted(sweep) + " --list", dir);
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find(sweep.string() + ":2:1: gird: unknown key; did you mean 'grid'?"),
            std::string::npos)
      << unknown.err;
  EXPECT_TRUE(unknown.out.empty());
}

TEST(SweepCli, UsageErrorsExitTwo) {
  const fs::path dir = FreshDirectory("sweep-cli-usage");
  const fs::path sweep = WriteFourRunSweep(dir);
  EXPECT_EQ(RunCuresim("sweep", dir).exit_code, 2);
  EXPECT_EQ(RunCuresim("sweep " + Quoted(dir / "missing.yaml"), dir).exit_code, 2);
  EXPECT_EQ(RunCuresim("sweep " + Quoted(sweep) + " -j 0", dir).exit_code, 2);
  EXPECT_EQ(RunCuresim("sweep " + Quoted(sweep) + " --list --index 1", dir).exit_code, 2);
  const auto range = RunCuresim("sweep " + Quoted(sweep) + " --index 4", dir);
  EXPECT_EQ(range.exit_code, 2);
  EXPECT_NE(range.err.find("--index = 4 must be < 4"), std::string::npos) << range.err;
}

TEST(SweepCli, FailingRunExitsOneIsInTheSummaryAndTheOthersFinish) {
  const fs::path dir = FreshDirectory("sweep-cli-failing");
  const fs::path sweep = WriteFourRunSweep(
      dir,
      "cases:\n"
      "  - {}\n"
      "  - {material.heat_capacity: 1.0e-300, material.conductivity: 0, material.heat_loss: 0}\n");
  const fs::path out = dir / "out";
  const auto r = RunCuresim("sweep " + Quoted(sweep) + " -j 2 -o " + Quoted(out), dir);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("curesim: run-0004: failed: non-finite temperature"), std::string::npos)
      << r.err;
  EXPECT_NE(r.out.find("8 runs, 4 finished, 4 failed"), std::string::npos) << r.out;
  const auto rows = Lines(ReadFile(out / "summary.csv"));
  ASSERT_EQ(rows.size(), 9u);
  EXPECT_NE(rows[1].find(",incomplete: t_end reached"), std::string::npos) << rows[1];
  EXPECT_NE(rows[5].find(",\"failed: non-finite temperature at t = "), std::string::npos)
      << rows[5];
  EXPECT_FALSE(fs::exists(out / "run-0004.h5"));
  EXPECT_TRUE(fs::exists(out / "run-0003.h5"));

  // The collect step sees the failure through the run's .status file.
  const std::string pool_summary = ReadFile(out / "summary.csv");
  const auto collect =
      RunCuresim("sweep " + Quoted(sweep) + " -o " + Quoted(out) + " --collect", dir);
  EXPECT_EQ(collect.exit_code, 1);
  EXPECT_EQ(ReadFile(out / "summary.csv"), pool_summary);
  const auto job = RunCuresim("sweep " + Quoted(sweep) + " -o " + Quoted(out) + " --index 6", dir);
  EXPECT_EQ(job.exit_code, 1);
  EXPECT_NE(job.err.find("curesim: run-0006: failed: non-finite"), std::string::npos) << job.err;
}

// Runs of about 15 s (an open-loop crawl over a fine grid), stopped after 1 s.
TEST(SweepCli, SigtermStopsTheRunningRunsWithoutPartialFilesAndRecordsThem) {
  const fs::path dir = FreshDirectory("sweep-cli-sigterm");
  WriteSmallBase(dir);
  const fs::path sweep = dir / "s.yaml";
  WriteFile(sweep,
            "scenario: base.yaml\n"
            "set: {time.t_end: 600, controller.velocity: 0.0005, target.cells: 1400}\n"
            "seeds: [1, 2, 3]\n");
  const fs::path out = dir / "out";
  const std::string command = std::string("timeout --preserve-status -s TERM 1 ") +
                              CURESIM_EXECUTABLE + " sweep " + Quoted(sweep) + " -j 2 -o " +
                              Quoted(out) + " > " + Quoted(dir / "out.txt") + " 2> " +
                              Quoted(dir / "err.txt");
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status)) << status;
  EXPECT_EQ(WEXITSTATUS(status), 1) << ReadFile(dir / "err.txt");
  const std::string err = ReadFile(dir / "err.txt");
  EXPECT_NE(err.find("run-0000: stopped: interrupted by a signal at t = "), std::string::npos)
      << err;
  EXPECT_NE(err.find("run-0002: stopped: not started"), std::string::npos) << err;
  for (const auto& entry : fs::directory_iterator(out)) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name == "summary.csv" || name == "summary-stats.csv" || name.ends_with(".status"))
        << "left behind: " << name;
  }
  const std::string summary = ReadFile(out / "summary.csv");
  EXPECT_NE(summary.find("run-0000,600,0.0005,1400,1,stopped: interrupted by a signal at t = "),
            std::string::npos)
      << summary;
  EXPECT_NE(summary.find("run-0002,600,0.0005,1400,3,stopped: not started"), std::string::npos)
      << summary;
}

}  // namespace
}  // namespace curesim
