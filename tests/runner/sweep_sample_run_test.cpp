// Sweeps with a `sample:` section, run: the drawn values in summary.csv and in the `curesim run`
// arguments of --list, an --index run equal to the pool's, and summary-stats.csv over the samples
// x seeds of each point with its percentiles (linear interpolation between order statistics,
// numpy's default), checked against values computed here from summary.csv.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "curesim/common/text.hpp"
#include "curesim/config/parameter_draws.hpp"
#include "curesim/config/sweep_file.hpp"
#include "curesim/runner/sweep.hpp"
#include "support/command.hpp"
#include "support/sweep_helpers.hpp"
#include "support/test_directory.hpp"

namespace curesim {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::TestDirectory;
using testing::WriteFile;
using testing::WriteSmallBase;

using CsvRow = std::vector<std::string>;

CsvRow SplitCsvLine(const std::string& line) {
  CsvRow fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == '"' && quoted && i + 1 < line.size() && line[i + 1] == '"') {
      fields.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

// The rows of a CSV file as column name -> cell.
std::vector<std::map<std::string, std::string>> ReadCsv(const fs::path& path,
                                                        CsvRow* header_out = nullptr) {
  std::istringstream lines(ReadFile(path));
  std::string line;
  std::getline(lines, line);
  const CsvRow header = SplitCsvLine(line);
  if (header_out != nullptr) *header_out = header;
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(lines, line)) {
    const CsvRow fields = SplitCsvLine(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < fields.size(); ++i) row[header[i]] = fields[i];
    rows.push_back(std::move(row));
  }
  return rows;
}

// Type 7 (numpy's "linear"), written out again for the test.
double Type7(std::vector<double> x, double q) {
  std::sort(x.begin(), x.end());
  const double h = (static_cast<double>(x.size()) - 1.0) * q;
  const double lower = std::floor(h);
  const auto j = static_cast<std::size_t>(lower);
  return j + 1 < x.size() ? x[j] + (h - lower) * (x[j + 1] - x[j]) : x.back();
}

TEST(LinearPercentile, MatchesHandComputedType7Values) {
  EXPECT_NEAR(runner::LinearPercentile({4, 1, 3, 2}, 0.05), 1.15, 1e-15);
  EXPECT_EQ(runner::LinearPercentile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_NEAR(runner::LinearPercentile({4, 1, 3, 2}, 0.95), 3.85, 1e-15);
  EXPECT_EQ(runner::LinearPercentile({4, 1, 3, 2}, 0.0), 1.0);
  EXPECT_EQ(runner::LinearPercentile({4, 1, 3, 2}, 1.0), 4.0);
  // numpy.percentile([3, 1, 4, 1, 5, 9, 2, 6], [5, 50, 95]) = [1, 3.5, 7.95].
  const std::vector<double> digits = {3, 1, 4, 1, 5, 9, 2, 6};
  EXPECT_EQ(runner::LinearPercentile(digits, 0.05), 1.0);
  EXPECT_EQ(runner::LinearPercentile(digits, 0.5), 3.5);
  EXPECT_NEAR(runner::LinearPercentile(digits, 0.95), 7.95, 1e-14);
  EXPECT_EQ(runner::LinearPercentile({0.25}, 0.05), 0.25);
  EXPECT_EQ(runner::LinearPercentile({0.25}, 0.95), 0.25);
  EXPECT_TRUE(std::isnan(runner::LinearPercentile({}, 0.5)));
}

// A point's replicates are its samples x seeds; the drawn keys' columns of the point are empty.
TEST(ReplicateStats, GroupsTheSamplesAndSeedsOfEachPoint) {
  config::Sweep sweep;
  sweep.override_keys = {"setpoint.cure", "controller.power"};
  sweep.drawn_keys = {"controller.power"};
  sweep.samples_per_point = 2;
  sweep.seeds_per_point = 2;
  runner::SweepSummary summary;
  summary.metric_names = {"cure_mean"};
  for (int k = 0; k < 8; ++k) {
    config::SweepRun run;
    run.overrides = {{"setpoint.cure", k < 4 ? "0.5" : "0.6"},
                     {"controller.power", (k / 2) % 2 == 0 ? "210" : "280"}};
    run.seed = 1 + k % 2;
    sweep.runs.push_back(run);
    summary.rows.push_back({"complete", true, {{"cure_mean", 1.0 + k}}});
  }
  const auto stats = runner::ComputeReplicateStats(sweep, summary);
  ASSERT_EQ(stats.size(), 2u);
  EXPECT_EQ(stats[1].first_run, 4u);
  EXPECT_EQ(stats[1].runs, 4u);
  EXPECT_EQ(stats[1].mean.at("cure_mean"), 6.5);  // runs 4..7: 5, 6, 7, 8
  EXPECT_NEAR(*stats[1].stddev.at("cure_mean"), std::sqrt(5.0 / 3.0), 1e-15);
  EXPECT_NEAR(stats[1].percentiles.at("cure_mean").p5, 5.15, 1e-14);
  EXPECT_EQ(stats[1].percentiles.at("cure_mean").p50, 6.5);
  EXPECT_NEAR(stats[1].percentiles.at("cure_mean").p95, 7.85, 1e-14);
  const std::string csv = runner::SummaryStatsCsv(sweep, summary);
  EXPECT_TRUE(
      csv.starts_with("first_run,setpoint.cure,controller.power,runs,finished,"
                      "cure_mean_mean,cure_mean_std,cure_mean_p5,cure_mean_p50,"
                      "cure_mean_p95\n"
                      "run-0000,0.5,,4,4,2.5,"))
      << csv;
  EXPECT_NE(csv.find("\nrun-0004,0.6,,4,4,6.5,"), std::string::npos) << csv;
}

constexpr const char* kSampleSweep =
    "scenario: base.yaml\n"
    "set: {time.t_end: 1}\n"
    "grid:\n"
    "  setpoint.cure: [0.5, 0.6]\n"
    "sample:\n"
    "  count: 4\n"
    "  seed: 3\n"
    "  method: latin_hypercube\n"
    "  draws:\n"
    "    controller.power: {uniform: [200, 300]}\n"
    "    material.kp_over_sqrt_kt: {log_normal: {median: 0.186, sigma: 0.2}}\n";

runner::SweepOptions Options(const fs::path& directory, int workers) {
  runner::SweepOptions options;
  options.directory = directory.string();
  options.workers = workers;
  options.host = "test";
  return options;
}

TEST(SweepSample, SummaryHasTheDrawsAndSummaryStatsTheirPercentiles) {
  const TestDirectory dir("sweep-sample-run");
  WriteSmallBase(dir.path());
  WriteFile(dir / "s.yaml", kSampleSweep);
  const config::Sweep sweep = config::LoadSweepFile((dir / "s.yaml").string());
  ASSERT_EQ(sweep.runs.size(), 8u);
  ASSERT_EQ(sweep.RunsPerPoint(), 4u);
  const fs::path out = dir / "out";
  const auto outcomes = runner::RunSweep(sweep, {}, Options(out, 2));
  for (const auto& o : outcomes) ASSERT_EQ(o.state, runner::SweepRunState::kFinished) << o.status;
  runner::WriteSweepSummary(sweep, runner::CollectSweep(sweep, out.string(), &outcomes),
                            out.string());

  // summary.csv: the drawn values, as the sampler draws them.
  const std::vector<std::string> keys = {"controller.power", "material.kp_over_sqrt_kt"};
  const auto draws = config::DrawParameters({{keys[0], config::UniformDistribution{200, 300}},
                                             {keys[1], config::LogNormalDistribution{0.186, 0.2}}},
                                            4, 3, config::SamplingMethod::kLatinHypercube);
  const auto runs = ReadCsv(out / "summary.csv");
  ASSERT_EQ(runs.size(), 8u);
  for (std::size_t r = 0; r < 8; ++r) {
    SCOPED_TRACE(r);
    EXPECT_EQ(runs[r].at("setpoint.cure"), r < 4 ? "0.5" : "0.6");
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_EQ(runs[r].at(keys[k]), common::ShortestText(draws[r % 4][k]));
      EXPECT_EQ(std::stod(runs[r].at(keys[k])), draws[r % 4][k]) << "bit for bit";
    }
  }

  // summary-stats.csv: one row per grid point, its statistics over its 4 samples.
  CsvRow header;
  const auto points = ReadCsv(out / "summary-stats.csv", &header);
  ASSERT_EQ(points.size(), 2u);
  std::size_t varying = 0;
  for (std::size_t p = 0; p < 2; ++p) {
    SCOPED_TRACE(p);
    const auto& point = points[p];
    EXPECT_EQ(point.at("first_run"), p == 0 ? "run-0000" : "run-0004");
    EXPECT_EQ(point.at("setpoint.cure"), p == 0 ? "0.5" : "0.6");
    EXPECT_EQ(point.at("controller.power"), "") << "drawn keys vary within the point";
    EXPECT_EQ(point.at("material.kp_over_sqrt_kt"), "");
    EXPECT_EQ(point.at("runs"), "4");
    EXPECT_EQ(point.at("finished"), "4");
    for (const std::string name : {"cure_mean", "cure_rms_deviation", "energy"}) {
      SCOPED_TRACE(name);
      const auto column = std::find(header.begin(), header.end(), name + "_mean");
      ASSERT_NE(column, header.end());
      ASSERT_LE(column + 5, header.end());
      EXPECT_EQ(CsvRow(column, column + 5), (CsvRow{name + "_mean", name + "_std", name + "_p5",
                                                    name + "_p50", name + "_p95"}));
      std::vector<double> x;
      for (std::size_t r = 4 * p; r < 4 * p + 4; ++r) x.push_back(std::stod(runs[r].at(name)));
      double mean = 0.0;
      for (const double v : x) mean += v / 4.0;
      double squares = 0.0;
      for (const double v : x) squares += (v - mean) * (v - mean);
      const double stddev = std::sqrt(squares / 3.0);
      if (stddev > 0.0) ++varying;
      const double scale = std::max(std::abs(mean), 1e-300);
      EXPECT_NEAR(std::stod(point.at(name + "_mean")), mean, 1e-13 * scale);
      EXPECT_NEAR(std::stod(point.at(name + "_std")), stddev, 1e-9 * scale);
      EXPECT_DOUBLE_EQ(std::stod(point.at(name + "_p5")), Type7(x, 0.05));
      EXPECT_DOUBLE_EQ(std::stod(point.at(name + "_p50")), Type7(x, 0.5));
      EXPECT_DOUBLE_EQ(std::stod(point.at(name + "_p95")), Type7(x, 0.95));
    }
  }
  EXPECT_GT(varying, 0u) << "the draws should change the metrics";
}

// `--list` and `--index K` work from the expanded runs: the drawn texts are the `curesim run`
// arguments, and run K alone writes the pool's file.
TEST(SweepSample, ListedArgumentsCarryTheDrawsAndAnIndexRunEqualsThePools) {
  const TestDirectory dir("sweep-sample-index");
  WriteSmallBase(dir.path());
  WriteFile(dir / "s.yaml", kSampleSweep);
  const config::Sweep sweep = config::LoadSweepFile((dir / "s.yaml").string());
  const auto arguments = runner::SweepRunArguments(sweep, 5, "jobs");
  const auto has = [&](const std::string& word) {
    return std::find(arguments.begin(), arguments.end(), word) != arguments.end();
  };
  EXPECT_TRUE(has("setpoint.cure=0.6"));
  for (const config::SweepOverride& o : sweep.runs[5].overrides) EXPECT_TRUE(has(o.Assignment()));
  EXPECT_TRUE(has("controller.power=" + sweep.runs[5].overrides[2].value));

  const auto pool = runner::RunSweep(sweep, {}, Options(dir / "pool", 2));
  const auto alone = runner::RunSweep(sweep, {5}, Options(dir / "jobs", 1));
  ASSERT_EQ(alone[5].state, runner::SweepRunState::kFinished) << alone[5].status;
  EXPECT_EQ(testing::RunFileDifferences(runner::SweepRunPath(sweep, (dir / "pool").string(), 5),
                                        runner::SweepRunPath(sweep, (dir / "jobs").string(), 5)),
            "");
}

}  // namespace
}  // namespace curesim
