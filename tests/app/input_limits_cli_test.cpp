// Hostile input on the command line: integer options read strictly, input files that are not
// files, empty scenarios and YAML that once hung or exploded. Each exits 2 at once with a message
// naming the option or FILE:LINE:COL and the key, and writes nothing.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <string>

#include "support/command.hpp"
#include "support/config_helpers.hpp"
#include "support/sweep_helpers.hpp"
#include "support/test_directory.hpp"

namespace curesim {
namespace {

namespace fs = std::filesystem;
using testing::RunCuresim;
using testing::SourcePath;
using testing::TestDirectory;
using testing::WriteFile;
using testing::WriteSmallBase;

// Appended piece by piece: `"'" + text` trips GCC 12's -Wrestrict false positive.
std::string Q(const fs::path& path) {
  std::string out = "'";
  out += path.string();
  out += '\'';
  return out;
}

TEST(InputLimitsCli, SeedIsADecimalInt64OrAnErrorNamingSeed) {
  TestDirectory dir("limits-seed");
  const fs::path base = WriteSmallBase(dir.path());
  const fs::path out = dir / "out.h5";
  for (const std::string seed : {"99999999999999999999", "0x10", "-1", "1e3", "16.0"}) {
    SCOPED_TRACE(seed);
    const auto r = RunCuresim("run " + Q(base) + " -o " + Q(out) + " --seed " + seed, dir.path());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(
        r.err.find("--seed: '" + seed + "' is not a decimal integer in [0, 9223372036854775807]"),
        std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
  // Leading zeros are decimal (CLI11 alone reads 010 as octal 8).
  const auto leading =
      RunCuresim("run " + Q(base) + " -o " + Q(out) + " --quiet --seed 010", dir.path());
  EXPECT_EQ(leading.exit_code, 0) << leading.err;
  EXPECT_TRUE(fs::exists(out));
}

TEST(InputLimitsCli, SweepJobsAndIndexAreDecimalIntegersInARange) {
  TestDirectory dir("limits-sweep");
  WriteSmallBase(dir.path());
  const fs::path sweep = dir / "s.yaml";
  WriteFile(sweep, "scenario: base.yaml\nseeds: [1, 2]\n");
  const fs::path results = dir / "results";
  const std::string prefix = "sweep " + Q(sweep) + " -o " + Q(results) + " ";
  const auto jobs = RunCuresim(prefix + "-j 0", dir.path());
  EXPECT_EQ(jobs.exit_code, 2);
  EXPECT_NE(jobs.err.find("--jobs: '0' is not a decimal integer in [1, 4096]"), std::string::npos)
      << jobs.err;
  const auto hex = RunCuresim(prefix + "-j 0x2", dir.path());
  EXPECT_EQ(hex.exit_code, 2);
  EXPECT_NE(hex.err.find("--jobs: '0x2' is not a decimal integer"), std::string::npos) << hex.err;
  const auto index = RunCuresim(prefix + "--index -1", dir.path());
  EXPECT_EQ(index.exit_code, 2);
  EXPECT_NE(index.err.find("--index: '-1' is not a decimal integer in [0, 9223372036854775807]"),
            std::string::npos)
      << index.err;
  const auto beyond = RunCuresim(prefix + "--index 2", dir.path());
  EXPECT_EQ(beyond.exit_code, 2);
  EXPECT_NE(beyond.err.find("--index = 2 must be < 2, the number of runs of the sweep"),
            std::string::npos)
      << beyond.err;
  EXPECT_FALSE(fs::exists(results));
}

TEST(InputLimitsCli, ScenarioThatIsNotARegularFileExitsTwoWithoutReadingIt) {
  TestDirectory dir("limits-files");
  const fs::path fifo = dir / "fifo.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const fs::path out = dir / "out.h5";
  for (const fs::path& scenario : {fs::path("/dev/zero"), fifo}) {
    SCOPED_TRACE(scenario);
    const auto r = RunCuresim("run " + Q(scenario) + " -o " + Q(out), dir.path());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find(scenario.string() + ": is not a regular file"), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(InputLimitsCli, EmptyScenarioExitsTwo) {
  TestDirectory dir("limits-empty");
  const fs::path empty = dir / "empty.yaml";
  WriteFile(empty, "# a comment, no key\n");
  const fs::path out = dir / "out.h5";
  const auto r = RunCuresim("run " + Q(empty) + " -o " + Q(out) + " --set name=x", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(empty.string() + ":1:1: scenario " + empty.string() + " is empty"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(InputLimitsCli, EveryScenarioRegressionInputExitsTwoWithAPosition) {
  TestDirectory dir("limits-regressions");
  const fs::path out = dir / "out.h5";
  for (const auto& entry : fs::directory_iterator(SourcePath("tests/fuzz/regressions/scenario"))) {
    SCOPED_TRACE(entry.path());
    const auto r = RunCuresim("check " + Q(entry.path()), dir.path());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("curesim: " + entry.path().string() + ":"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty());
  }
}

}  // namespace
}  // namespace curesim
