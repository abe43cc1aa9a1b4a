// `output.level` and `output.frames` end to end: the same run written at each level (the final
// level's datasets are the full file's last records, bit for bit; the metrics are the same at
// every level), float32 frames, `curesim compare` across levels, and a sweep at the metrics level
// through --resume and --collect.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "support/command.hpp"
#include "support/hdf5_reader.hpp"
#include "support/sweep_helpers.hpp"
#include "support/test_directory.hpp"

namespace curesim {
namespace {

namespace fs = std::filesystem;
using support::H5Reader;
using testing::ReadFile;
using testing::RunCuresim;
using testing::ShellWord;
using testing::WriteFile;

// The (time, x) histories and the name of their last record at the final level.
const std::vector<std::pair<std::string, std::string>> kLastRecords{
    {"/plant/cure", "/plant/final_cure"},
    {"/plant/temperature", "/plant/final_temperature"},
    {"/sensor/temperature", "/sensor/final_temperature"},
    {"/estimate/cure", "/estimate/final_cure"},
    {"/estimate/absorption", "/estimate/final_absorption"},
    {"/estimate/cure_std", "/estimate/final_cure_std"},
    {"/estimate/absorption_std", "/estimate/final_absorption_std"}};

// The line of a compare report that names `item` (followed by a blank).
std::string LineOf(const std::string& report, const std::string& item) {
  std::istringstream lines(report);
  for (std::string line; std::getline(lines, line);) {
    if (line.find(" " + item + " ") != std::string::npos) return line;
  }
  return "";
}

// Equal bit for bit: a NaN (a step whose controller solved no QP has cost NaN) equals itself.
::testing::AssertionResult BitForBit(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) {
    return ::testing::AssertionFailure() << a.size() << " against " << b.size() << " values";
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) {
      return ::testing::AssertionFailure() << "value " << i << ": " << a[i] << " against " << b[i];
    }
  }
  return ::testing::AssertionSuccess();
}

bool IsWallClock(const std::string& name) {
  return name == "/controller/solve_time" || name.starts_with("solve_time");
}

// The shipped uneven scenario as the golden cases cut it (3 s of scan, 70 cells), MPC on the
// DEKF's estimate: run once per level, and once with float32 frames.
class OutputLevels : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    directory_ = new testing::TestDirectory("output-levels");
    for (const char* level : {"full", "final", "metrics"}) {
      Run(std::string(level) + ".h5", " --set output.level=" + std::string(level));
    }
    Run("full-float32.h5", " --set output.frames=float32");
    Run("final-float32.h5", " --set output.level=final --set output.frames=float32");
    Run("metrics-again.h5", " --set output.level=metrics");
  }
  static void TearDownTestSuite() {
    delete directory_;
    directory_ = nullptr;
  }

  static void Run(const std::string& file, const std::string& sets) {
    const auto r =
        RunCuresim("run " + ShellWord(fs::path(CURESIM_SOURCE_DIR) / "scenarios/uneven.yaml") +
                       " --set time.t_end=3 --set target.cells=70 -o " + ShellWord(Path(file)) +
                       " --quiet" + sets,
                   directory_->path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static std::string Path(const std::string& file) { return (directory_->path() / file).string(); }

  static testing::CommandResult Compare(const std::string& golden, const std::string& result) {
    return RunCuresim("compare " + ShellWord(Path(golden)) + " " + ShellWord(Path(result)),
                      directory_->path());
  }

  static testing::TestDirectory* directory_;
};

testing::TestDirectory* OutputLevels::directory_ = nullptr;

TEST_F(OutputLevels, EachFileRecordsItsLevelAndTheScenarioItsKeys) {
  for (const char* level : {"full", "final", "metrics"}) {
    const H5Reader file(Path(std::string(level) + ".h5"));
    EXPECT_EQ(file.ReadStringAttribute("/", "output_level"), level);
    const std::string scenario = file.ReadStringDataset("/input/scenario");
    EXPECT_NE(scenario.find("\n  level: " + std::string(level) + "\n  frames: float64\n"),
              std::string::npos)
        << scenario;
  }
}

TEST_F(OutputLevels, FinalDatasetsAreTheLastRecordsOfTheFullFileBitForBit) {
  const H5Reader full(Path("full.h5"));
  const H5Reader final_file(Path("final.h5"));
  const std::size_t cells = full.ReadDoubles("/x").values.size();
  ASSERT_EQ(cells, 70u);
  for (const auto& [history, last] : kLastRecords) {
    SCOPED_TRACE(last);
    const support::DatasetValues frames = full.ReadDoubles(history);
    ASSERT_EQ(frames.shape.size(), 2u);
    const std::vector<double> row(frames.values.end() - static_cast<std::ptrdiff_t>(cells),
                                  frames.values.end());
    const support::DatasetValues read = final_file.ReadDoubles(last);
    EXPECT_EQ(read.shape, std::vector<hsize_t>{cells});
    EXPECT_TRUE(BitForBit(read.values, row));
    EXPECT_FALSE(final_file.Exists(history));
  }
  // The per-step histories and the x datasets are the full file's (the solve times are wall-clock).
  for (const std::string& path : final_file.ListDatasets()) {
    if (path.find("/final_") != std::string::npos || IsWallClock(path)) continue;
    SCOPED_TRACE(path);
    if (path == "/input/scenario") continue;
    EXPECT_TRUE(BitForBit(final_file.ReadDoubles(path).values, full.ReadDoubles(path).values));
  }
  EXPECT_GT(final_file.ReadDoubles("/time").values.size(), 50u);
}

TEST_F(OutputLevels, MetricsAreTheSameAtEveryLevelBitForBit) {
  const H5Reader full(Path("full.h5"));
  const std::vector<std::string> names = full.AttributeNames("/metrics");
  ASSERT_GE(names.size(), 12u);
  for (const char* other : {"final.h5", "metrics.h5", "full-float32.h5"}) {
    SCOPED_TRACE(other);
    const H5Reader file(Path(other));
    EXPECT_EQ(file.AttributeNames("/metrics"), names);
    for (const std::string& name : names) {
      if (IsWallClock(name)) continue;
      EXPECT_EQ(file.ReadDoubleAttribute("/metrics", name),
                full.ReadDoubleAttribute("/metrics", name))
          << name;
    }
    EXPECT_EQ(file.ReadStringAttribute("/", "status"), full.ReadStringAttribute("/", "status"));
  }
  const H5Reader metrics(Path("metrics.h5"));
  EXPECT_EQ(metrics.ListDatasets(), std::vector<std::string>{"/input/scenario"});
}

TEST_F(OutputLevels, LowerLevelsAreSmaller) {
  const auto full = fs::file_size(Path("full.h5"));
  const auto final_size = fs::file_size(Path("final.h5"));
  const auto metrics = fs::file_size(Path("metrics.h5"));
  EXPECT_LT(final_size * 4, full) << final_size << " vs " << full;
  EXPECT_LT(metrics * 2, final_size) << metrics << " vs " << final_size;
  EXPECT_LT(fs::file_size(Path("full-float32.h5")), full);
}

TEST_F(OutputLevels, Float32FramesAreTheFloat64FramesRoundedToNearest) {
  for (const auto& [full_name, f32_name, frames] :
       {std::tuple{"full.h5", "full-float32.h5", "/sensor/temperature"},
        std::tuple{"final.h5", "final-float32.h5", "/sensor/final_temperature"}}) {
    SCOPED_TRACE(f32_name);
    const H5Reader f64(Path(full_name));
    const H5Reader f32(Path(f32_name));
    const auto type = f32.DatasetType(frames);
    EXPECT_EQ(type.type_class, H5T_FLOAT);
    EXPECT_EQ(type.size, 4u);
    EXPECT_EQ(f64.DatasetType(frames).size, 8u);
    const std::vector<double> exact = f64.ReadDoubles(frames).values;
    const std::vector<double> rounded = f32.ReadDoubles(frames).values;
    ASSERT_EQ(rounded.size(), exact.size());
    for (std::size_t i = 0; i < exact.size(); ++i) {
      ASSERT_EQ(rounded[i], static_cast<double>(static_cast<float>(exact[i]))) << i;
      ASSERT_LE(std::abs(rounded[i] - exact[i]), 6e-8 * std::abs(exact[i])) << i;
    }
    // Everything else is the float64 file's, bit for bit and as float64.
    EXPECT_EQ(f32.ListDatasets(), f64.ListDatasets());
    for (const std::string& path : f32.ListDatasets()) {
      if (path == frames || path == "/input/scenario" || IsWallClock(path)) continue;
      SCOPED_TRACE(path);
      EXPECT_EQ(f32.DatasetType(path).size, f64.DatasetType(path).size);
      EXPECT_TRUE(BitForBit(f32.ReadDoubles(path).values, f64.ReadDoubles(path).values));
    }
  }
}

TEST_F(OutputLevels, CompareOfTwoFilesOfOneLevelPasses) {
  const auto r = Compare("metrics.h5", "metrics-again.h5");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("within tolerance"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("levels  "), std::string::npos) << r.out;
}

TEST_F(OutputLevels, CompareOfFilesOfTwoLevelsReportsWhatIsMissingAndExitsOne) {
  const auto r = Compare("full.h5", "metrics.h5");
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_TRUE(r.err.empty()) << "a difference, not an error: " << r.err;
  EXPECT_NE(r.out.find("levels  the files were written at different output levels (golden "
                       "`full`, result `metrics`)"),
            std::string::npos)
      << r.out;
  for (const char* missing : {"MISSING  /plant/cure ", "MISSING  /sensor/temperature ",
                              "MISSING  /actuator/power ", "MISSING  /time "}) {
    EXPECT_NE(r.out.find(missing), std::string::npos) << missing << "\n" << r.out;
  }
  EXPECT_TRUE(LineOf(r.out, "/metrics@cure_rms_deviation").starts_with("ok ")) << r.out;

  const auto versus_final = Compare("full.h5", "final.h5");
  EXPECT_EQ(versus_final.exit_code, 1) << versus_final.err;
  EXPECT_NE(versus_final.out.find("EXTRA    /plant/final_cure "), std::string::npos)
      << versus_final.out;
  EXPECT_TRUE(LineOf(versus_final.out, "/actuator/power").starts_with("ok ")) << versus_final.out;
  const auto json = RunCuresim(
      "compare " + ShellWord(Path("final.h5")) + " " + ShellWord(Path("metrics.h5")) + " --json",
      directory_->path());
  EXPECT_EQ(json.exit_code, 1) << json.err;
  EXPECT_NE(json.out.find("\"output_level\": {\"golden\": \"final\", \"result\": \"metrics\"}"),
            std::string::npos)
      << json.out;
}

TEST(OutputLevelKeys, BadValuesAreInputErrors) {
  const testing::TestDirectory dir("output-level-keys");
  WriteFile(dir / "s.yaml", "name: s\ntime: {t_end: 0.2}\ntarget: {cells: 20}\n");
  const auto level = RunCuresim("run " + ShellWord(dir / "s.yaml") + " -o " +
                                    ShellWord(dir / "a.h5") + " --set output.level=half",
                                dir.path());
  EXPECT_EQ(level.exit_code, 2);
  EXPECT_NE(level.err.find("output.level = half must be one of: full, final, metrics"),
            std::string::npos)
      << level.err;
  const auto frames = RunCuresim("run " + ShellWord(dir / "s.yaml") + " -o " +
                                     ShellWord(dir / "a.h5") + " --set output.frames=float16",
                                 dir.path());
  EXPECT_EQ(frames.exit_code, 2);
  EXPECT_NE(frames.err.find("output.frames = float16 must be one of: float64, float32"),
            std::string::npos)
      << frames.err;
  EXPECT_FALSE(fs::exists(dir / "a.h5"));
}

// summary.csv without its timing cells, and the `output.level` column's cells emptied: the one
// column in which a sweep at one level differs from the same sweep at another.
std::string WithoutLevelAndTiming(const std::string& csv) {
  std::string out;
  std::istringstream lines(testing::CsvWithoutTiming(csv));
  std::size_t column = std::string::npos;
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string> fields(1);
    for (const char c : line) {
      if (c == ',') {
        fields.emplace_back();
      } else {
        fields.back() += c;
      }
    }
    if (column == std::string::npos) {
      for (std::size_t i = 0; i < fields.size(); ++i) {
        if (fields[i] == "output.level") column = i;
      }
    } else if (column < fields.size()) {
      fields[column].clear();
    }
    for (std::size_t i = 0; i < fields.size(); ++i) out += (i > 0 ? "," : "") + fields[i];
    out += "\n";
  }
  return out;
}

TEST(OutputLevelSweep, MetricsLevelResumesAndCollectsToTheSummaryOfTheFullLevel) {
  const testing::TestDirectory dir("output-level-sweep");
  testing::WriteSmallBase(dir.path());
  for (const char* level : {"full", "metrics"}) {
    WriteFile(dir / (std::string(level) + ".yaml"),
              "scenario: base.yaml\nset: {output.level: " + std::string(level) +
                  "}\ngrid:\n  setpoint.cure: [0.4, 0.6]\nseeds: [1, 2]\n");
  }
  const auto sweep = [&](const std::string& level, const std::string& options) {
    return RunCuresim("sweep " + ShellWord(dir / (level + ".yaml")) + " -o " +
                          ShellWord(dir / level) + " " + options,
                      dir.path());
  };
  const auto full = sweep("full", "-j 2 -q");
  ASSERT_EQ(full.exit_code, 0) << full.err;
  const auto metrics = sweep("metrics", "-j 2 -q");
  ASSERT_EQ(metrics.exit_code, 0) << metrics.err;
  const std::string full_summary = ReadFile(dir / "full" / "summary.csv");
  const std::string metrics_summary = ReadFile(dir / "metrics" / "summary.csv");
  EXPECT_NE(metrics_summary.find(",metrics,"), std::string::npos) << metrics_summary;
  EXPECT_EQ(WithoutLevelAndTiming(metrics_summary), WithoutLevelAndTiming(full_summary));
  EXPECT_EQ(WithoutLevelAndTiming(ReadFile(dir / "metrics" / "summary-stats.csv")),
            WithoutLevelAndTiming(ReadFile(dir / "full" / "summary-stats.csv")));
  const H5Reader run((dir / "metrics" / "run-0001.h5").string());
  EXPECT_EQ(run.ReadStringAttribute("/", "output_level"), "metrics");
  EXPECT_EQ(run.ListDatasets(), std::vector<std::string>{"/input/scenario"});

  // --resume reads each metrics-level file as finished: it runs only the one that is gone.
  const fs::path metrics_dir = dir / "metrics";
  const auto kept = fs::last_write_time(metrics_dir / "run-0002.h5");
  fs::remove(metrics_dir / "run-0001.h5");
  fs::remove(metrics_dir / "summary.csv");
  const auto resumed = sweep("metrics", "--resume -q");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(fs::last_write_time(metrics_dir / "run-0002.h5"), kept);
  EXPECT_TRUE(fs::exists(metrics_dir / "run-0001.h5"));
  EXPECT_EQ(testing::CsvWithoutTiming(ReadFile(metrics_dir / "summary.csv")),
            testing::CsvWithoutTiming(metrics_summary));

  // --collect reads the metrics from the files: the same bytes as the pool's summary.
  const std::string resumed_summary = ReadFile(metrics_dir / "summary.csv");
  fs::remove(metrics_dir / "summary.csv");
  const auto collect = sweep("metrics", "--collect -q");
  EXPECT_EQ(collect.exit_code, 0) << collect.err;
  EXPECT_EQ(ReadFile(metrics_dir / "summary.csv"), resumed_summary);

  // Another level is another resolved scenario: --resume reruns every run.
  WriteFile(dir / "metrics.yaml",
            "scenario: base.yaml\nset: {output.level: final}\ngrid:\n  setpoint.cure: [0.4, 0.6]\n"
            "seeds: [1, 2]\n");
  const auto rerun = sweep("metrics", "--resume -q");
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  EXPECT_NE(fs::last_write_time(metrics_dir / "run-0002.h5"), kept);
  EXPECT_EQ(
      H5Reader((metrics_dir / "run-0002.h5").string()).ReadStringAttribute("/", "output_level"),
      "final");
}

}  // namespace
}  // namespace curesim
