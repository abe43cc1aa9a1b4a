// Nothing exits 0 that did not do its job, end to end: a run beyond the cost budget or with a
// physically meaningless input is bad input (exit 2, the key's position, no file); a run whose
// controller failed is written with a `failed: ...` status and exits 1, and a sweep counts it as
// failed; keys that do not apply to the scenario's controller are not held against it.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/command.hpp"
#include "support/hdf5_reader.hpp"
#include "support/test_directory.hpp"

namespace curesim {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::RunCuresim;
using testing::TestDirectory;
using testing::WriteFile;

const std::string kUneven = std::string(CURESIM_SOURCE_DIR) + "/scenarios/uneven.yaml";
const std::string kUniformLow = std::string(CURESIM_SOURCE_DIR) + "/scenarios/uniform-low.yaml";
// One solver iteration and no pull to the plan's speed: the MPC's solve fails on most steps.
const std::string kFailingSolver =
    " --set controller.mpc.solver.max_iterations=1"
    " --set controller.mpc.position_increment_weight=0";

// `run SCENARIO ARGUMENTS -o DIR/out.h5`: the result, and whether the file is there.
struct RunResult {
  testing::CommandResult command;
  bool wrote = false;
};
RunResult RunInto(const TestDirectory& dir, const std::string& scenario, const std::string& args) {
  const fs::path out = dir / "out.h5";
  RunResult r{RunCuresim("run '" + scenario + "' " + args + " -o '" + out.string() + "' --quiet",
                         dir.path()),
              false};
  r.wrote = fs::exists(out);
  return r;
}

TEST(RunFailureCli, OverflowingStepCountsAreBadInputNotARunOfOneStep) {
  const TestDirectory dir("run-failure-steps");
  const RunResult end = RunInto(dir, kUneven, "--set time.t_end=1.0e9");
  EXPECT_EQ(end.command.exit_code, 2);
  EXPECT_NE(end.command.err.find("--set time.t_end=1.0e9:1:12: time.t_end = 1e+09: the run's "
                                 "history would hold 1.58e+14 bytes"),
            std::string::npos)
      << end.command.err;
  EXPECT_FALSE(end.wrote);
  const RunResult dt = RunInto(dir, kUneven, "--set time.plant_dt=1.0e-12");
  EXPECT_EQ(dt.command.exit_code, 2);
  EXPECT_NE(dt.command.err.find("--set time.plant_dt=1.0e-12:1:15: time.plant_dt = 1e-12 gives "
                                "5e+10 plant steps per control step"),
            std::string::npos)
      << dt.command.err;
  EXPECT_FALSE(dt.wrote);
}

TEST(RunFailureCli, AHistoryWithoutBoundIsRefusedBeforeTheRun) {
  const TestDirectory dir("run-failure-history");
  WriteFile(dir / "parked.yaml",
            "time: {t_end: 1e7}\ncontroller: {type: open_loop, velocity: 0}\n");
  const RunResult parked = RunInto(dir, (dir / "parked.yaml").string(), "");
  EXPECT_EQ(parked.command.exit_code, 2);
  EXPECT_NE(parked.command.err.find("parked.yaml:1:15: time.t_end = 1e+07: the run's history"),
            std::string::npos)
      << parked.command.err;
  EXPECT_FALSE(parked.wrote);
}

TEST(RunFailureCli, AMeaninglessLampPowerIsBadInput) {
  const TestDirectory dir("run-failure-power");
  const RunResult r = RunInto(dir, kUneven, "--set source.power_max=1.0e300");
  EXPECT_EQ(r.command.exit_code, 2);
  EXPECT_NE(r.command.err.find("--set source.power_max=1.0e300:1:18: source.power_max = 1.0e300 "
                               "must be in (0, 10000]"),
            std::string::npos)
      << r.command.err;
  EXPECT_FALSE(r.wrote);
}

TEST(RunFailureCli, AFailedControllerWritesAFailedStatusAndExitsOne) {
  const TestDirectory dir("run-failure-controller");
  const RunResult r = RunInto(dir, kUneven, kFailingSolver);
  EXPECT_EQ(r.command.exit_code, 1) << r.command.err;
  EXPECT_NE(r.command.err.find("uneven.yaml: run failed: the controller's solve failed on "),
            std::string::npos)
      << r.command.err;
  ASSERT_TRUE(r.wrote);
  const support::H5Reader file((dir / "out.h5").string());
  const std::string status = file.ReadStringAttribute("/", "status");
  EXPECT_EQ(status.rfind("failed: the controller's solve failed on ", 0), 0u) << status;
}

TEST(RunFailureCli, ASweepCountsAFailedControllerAsFailed) {
  const TestDirectory dir("run-failure-sweep");
  WriteFile(dir / "s.yaml", "name: failing\nscenario: " + kUneven +
                                "\ncases:\n  - {}\n  - {controller.mpc.solver.max_iterations: 1, "
                                "controller.mpc.position_increment_weight: 0}\n");
  const fs::path out = dir / "out";
  const auto r = RunCuresim(
      "sweep '" + (dir / "s.yaml").string() + "' -j 1 -o '" + out.string() + "'", dir.path());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("run-0001: failed: the controller's solve failed on "), std::string::npos)
      << r.err;
  const std::string csv = ReadFile(out / "summary.csv");
  EXPECT_NE(csv.find("\nrun-0000,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",complete,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",failed: the controller's solve failed on "), std::string::npos) << csv;
  // The collect step reads the same from the files.
  const auto collect = RunCuresim(
      "sweep '" + (dir / "s.yaml").string() + "' -o '" + out.string() + "' --collect", dir.path());
  EXPECT_EQ(collect.exit_code, 1) << collect.err;
  EXPECT_EQ(ReadFile(out / "summary.csv"), csv);
}

TEST(RunFailureCli, OpenLoopKeysAreCheckedOnlyForTheOpenLoop) {
  const TestDirectory dir("run-failure-keys");
  const RunResult mpc = RunInto(dir, kUniformLow, "--set source.power_max=200");
  EXPECT_EQ(mpc.command.exit_code, 0) << mpc.command.err;
  const RunResult fast =
      RunInto(dir, kUniformLow, "--set controller.type=open_loop --set controller.velocity=0.3");
  EXPECT_EQ(fast.command.exit_code, 2);
  EXPECT_NE(fast.command.err.find("--set controller.velocity=0.3:1:21: controller.velocity = 0.3 "
                                  "must be <= actuator.velocity_max = 0.2"),
            std::string::npos)
      << fast.command.err;
}

}  // namespace
}  // namespace curesim
