// The command line end to end: exit codes, diagnostics on stderr, no partial output.
#include <gtest/gtest.h>

#include <filesystem>

#include "curesim/io/run_file_layout.hpp"
#include "curesim/version.hpp"
#include "support/command.hpp"

namespace curesim {
namespace {

namespace fs = std::filesystem;
using testing::FreshDirectory;
using testing::RunCuresim;
using testing::WriteFile;

TEST(Cli, BadScenarioExitsTwoWithPositionAndWritesNothing) {
  const fs::path dir = FreshDirectory("cli-bad");
  const fs::path scenario = dir / "bad.yaml";
  const fs::path out = dir / "out.h5";
  WriteFile(scenario, "name: bad\nsetpoint:\n  cure: 2.5\n");
  const auto r = RunCuresim("run '" + scenario.string() + "' -o '" + out.string() + "'", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(scenario.string() + ":3:9: setpoint.cure"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 3)
      << "only bad.yaml, stdout.txt and stderr.txt may exist";
}

TEST(Cli, MissingScenarioFileExitsTwo) {
  const fs::path dir = FreshDirectory("cli-missing");
  const auto r = RunCuresim("run '" + (dir / "nope.yaml").string() + "'", dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nope.yaml"), std::string::npos) << r.err;
}

TEST(Cli, UsageErrorsExitTwoNotCli11Codes) {
  const fs::path dir = FreshDirectory("cli-usage");
  EXPECT_EQ(RunCuresim("", dir).exit_code, 2);
  EXPECT_EQ(RunCuresim("frobnicate", dir).exit_code, 2);
  EXPECT_EQ(RunCuresim("run", dir).exit_code, 2);
  EXPECT_EQ(RunCuresim("run x.yaml --no-such-flag", dir).exit_code, 2);
  EXPECT_EQ(RunCuresim("run x.yaml --seed abc", dir).exit_code, 2);
  EXPECT_EQ(RunCuresim("--help", dir).exit_code, 0);
}

TEST(Cli, BadOverrideExitsTwoAndNamesTheOverride) {
  const fs::path dir = FreshDirectory("cli-set");
  const fs::path scenario = dir / "ok.yaml";
  const fs::path out = dir / "out.h5";
  WriteFile(scenario, "name: ok\n");
  const auto r = RunCuresim(
      "run '" + scenario.string() + "' -o '" + out.string() + "' --set actuator.velocity_max=-1",
      dir);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("actuator.velocity_max"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, CheckPrintsTheResolvedScenarioWithOverrides) {
  const fs::path dir = FreshDirectory("cli-check");
  const fs::path scenario = dir / "ok.yaml";
  WriteFile(scenario, "name: ok\n");
  const auto r = RunCuresim("check '" + scenario.string() + "' --set setpoint.cure=0.7", dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("cure: 0.7"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("velocity_max: 0.2"), std::string::npos) << r.out;
}

TEST(Cli, RunWritesTheFileAtomicallyAndExitsZero) {
  const fs::path dir = FreshDirectory("cli-run");
  const fs::path scenario = dir / "ok.yaml";
  const fs::path out = dir / "sub" / "out.h5";
  WriteFile(scenario, "name: ok\ntime: {t_end: 2.0}\n");
  const auto r =
      RunCuresim("run '" + scenario.string() + "' -o '" + out.string() + "' --quiet", dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
  EXPECT_TRUE(r.out.empty()) << r.out;
  for (const auto& entry : fs::directory_iterator(out.parent_path())) {
    EXPECT_EQ(entry.path().filename(), "out.h5") << "leftover " << entry.path();
  }
}

TEST(Cli, VersionPrintsTheVersionAndTheGitCommit) {
  const fs::path dir = FreshDirectory("cli-version");
  const auto r = RunCuresim("--version", dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out,
            std::string(kSoftwareName) + " " + kSoftwareVersion + " (git " + kGitCommit + ")\n");
  EXPECT_NE(std::string(kGitCommit), "");
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST(Cli, LayoutPrintsTheRunFileLayoutTables) {
  const fs::path dir = FreshDirectory("cli-layout");
  const auto r = RunCuresim("layout", dir);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, io::FormatRunFileLayoutMarkdown());
}

}  // namespace
}  // namespace curesim
