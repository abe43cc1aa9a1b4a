// The run file's target, end to end: a target that cannot be written is bad input found before
// the run (exit 2, the path named, nothing written); an I/O failure while writing (a full disk)
// is a failed run (exit 1, a message, no crash, no temporary left); temporaries of killed writers
// are removed by the next run or sweep into that directory.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <filesystem>
#include <string>
#include <vector>

#include "support/command.hpp"
#include "support/sweep_helpers.hpp"
#include "support/test_directory.hpp"
#include "support/tmpfs_mount.hpp"

namespace curesim {
namespace {

namespace fs = std::filesystem;
using testing::ReadFile;
using testing::RunCuresim;
using testing::TestDirectory;
using testing::TmpfsMount;
using testing::WriteFile;
using testing::WriteSmallBase;

std::string Quoted(const fs::path& path) { return "'" + path.string() + "'"; }

std::vector<std::string> Entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

std::string ThisHost() {
  char name[HOST_NAME_MAX + 1] = {};
  gethostname(name, sizeof name - 1);
  return name;
}

// The pid of a process that has ended (and been reaped).
pid_t DeadPid() {
  const pid_t child = fork();
  if (child == 0) _exit(0);
  int status = 0;
  waitpid(child, &status, 0);
  return child;
}

class OutputTarget : public ::testing::Test {
 protected:
  OutputTarget() { base_ = WriteSmallBase(dir_.path()); }

  // `curesim run base.yaml ARGS` in the test directory.
  testing::CommandResult Run(const std::string& arguments) {
    return RunCuresim("run " + Quoted(base_) + " --quiet " + arguments, dir_.path());
  }

  // Exit 2 before the run, the path and `key` named, no HDF5 file anywhere in the directory.
  void ExpectRejected(const testing::CommandResult& r, const std::string& path,
                      const std::string& key) {
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(": " + key + ": "), std::string::npos) << r.err;
    for (const auto& entry : fs::recursive_directory_iterator(dir_.path())) {
      EXPECT_NE(entry.path().extension(), ".h5") << entry.path();
      EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
    }
  }

  const TestDirectory dir_{"output-target"};
  fs::path base_;
};

TEST_F(OutputTarget, RunRejectsADirectoryBeforeTheRun) {
  fs::create_directory(dir_ / "out");
  const auto r = Run("-o " + Quoted(dir_ / "out"));
  ExpectRejected(r, (dir_ / "out").string(), "-o");
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(dir_ / "out"));
}

TEST_F(OutputTarget, RunRejectsAPathBelowARegularFile) {
  WriteFile(dir_ / "blocker", "a file\n");
  const auto r = Run("-o " + Quoted(dir_ / "blocker/sub/run.h5"));
  ExpectRejected(r, (dir_ / "blocker/sub/run.h5").string(), "-o");
  EXPECT_NE(r.err.find("'" + (dir_ / "blocker").string() + "' is not a directory"),
            std::string::npos)
      << r.err;
}

TEST_F(OutputTarget, RunRejectsTheScenarioFileItselfUnderAnyName) {
  const std::string before = ReadFile(base_);
  fs::create_hard_link(base_, dir_ / "alias.h5");
  for (const fs::path& target : {base_, dir_ / "alias.h5", dir_ / "." / "base.yaml"}) {
    const auto r = Run("-o " + Quoted(target));
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(target.string() + ": -o: is the input file"), std::string::npos) << r.err;
  }
  EXPECT_EQ(ReadFile(base_), before);
}

TEST_F(OutputTarget, RunRejectsAnEmptyOutputInsteadOfFallingBack) {
  const auto r = Run("-o ''");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("-o: the output path is empty"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "results"));
}

TEST_F(OutputTarget, RunRejectsANameThatWouldLeaveResults) {
  WriteFile(dir_ / "escape.yaml", "name: ../../escape\ntime: {t_end: 1.0}\ntarget: {cells: 40}\n");
  fs::create_directories(dir_ / "work");
  const auto r = RunCuresim("run " + Quoted(dir_ / "escape.yaml") + " --quiet", dir_ / "work");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((dir_ / "escape.yaml").string() + ": name = \"../../escape\" must be a "
                                                         "plain file name"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "escape.h5"));
  EXPECT_FALSE(fs::exists(dir_ / "work/results"));
}

TEST_F(OutputTarget, RunRejectsAReadOnlyFileSystem) {
  TmpfsMount mount(dir_ / "ro", "size=64k");
  if (!mount.mounted()) GTEST_SKIP() << mount.why_not();
  ASSERT_TRUE(mount.MakeReadOnly());
  const auto r = Run("-o " + Quoted(dir_ / "ro/sub/run.h5"));
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find((dir_ / "ro/sub/run.h5").string() + ": -o: cannot be written"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("Read-only file system"), std::string::npos) << r.err;
}

TEST_F(OutputTarget, SweepRejectsBadDirectoriesBeforeAnyRun) {
  WriteFile(dir_ / "s.yaml", "name: two\nscenario: base.yaml\nseeds: [1, 2]\n");
  WriteFile(dir_ / "file", "x\n");
  const std::string sweep = "sweep " + Quoted(dir_ / "s.yaml") + " -q ";
  const auto file = RunCuresim(sweep + "-o " + Quoted(dir_ / "file"), dir_.path());
  EXPECT_EQ(file.exit_code, 2) << file.err;
  EXPECT_NE(file.err.find((dir_ / "file").string() + ": -o: is not a directory"), std::string::npos)
      << file.err;
  const auto below = RunCuresim(sweep + "-o " + Quoted(dir_ / "file/sub"), dir_.path());
  EXPECT_EQ(below.exit_code, 2) << below.err;
  const auto empty = RunCuresim(sweep + "-o ''", dir_.path());
  EXPECT_EQ(empty.exit_code, 2) << empty.err;
  EXPECT_NE(empty.err.find("-o: the output directory is empty"), std::string::npos) << empty.err;
  const auto job = RunCuresim(sweep + "-o " + Quoted(dir_ / "file") + " --index 1", dir_.path());
  EXPECT_EQ(job.exit_code, 2) << job.err;
  EXPECT_FALSE(fs::exists(dir_ / "results"));

  WriteFile(dir_ / "up.yaml", "name: ../up\nscenario: base.yaml\nseeds: [1]\n");
  const auto up = RunCuresim("sweep " + Quoted(dir_ / "up.yaml") + " -q", dir_.path());
  EXPECT_EQ(up.exit_code, 2) << up.err;
  EXPECT_NE(up.err.find("up.yaml:1:7: name = "), std::string::npos) << up.err;
  EXPECT_FALSE(fs::exists(dir_ / "up"));
}

TEST_F(OutputTarget, FullDiskFailsTheRunWithAMessageAndLeavesNoTemporary) {
  TmpfsMount mount(dir_ / "full", "size=300k");
  if (!mount.mounted()) GTEST_SKIP() << mount.why_not();
  WriteFile(dir_ / "big.yaml",
            "name: big\ntime: {t_end: 10.0}\ntarget: {cells: 200}\n"
            "controller: {type: open_loop, velocity: 0.05, power: 300}\n"
            "estimator: {type: perfect}\n");
  const fs::path target = dir_ / "full/run.h5";
  const auto r =
      RunCuresim("run " + Quoted(dir_ / "big.yaml") + " --quiet -o " + Quoted(target), dir_.path());
  EXPECT_EQ(r.exit_code, 1) << r.err;  // not 139: no crash in HDF5's shutdown
  EXPECT_NE(r.err.find("cannot write run file '" + target.string() + "'"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_TRUE(Entries(dir_ / "full").empty());

  WriteFile(dir_ / "s.yaml", "name: two\nscenario: big.yaml\nseeds: [1, 2]\n");
  const auto sweep =
      RunCuresim("sweep " + Quoted(dir_ / "s.yaml") + " -q -j 2 -o " + Quoted(dir_ / "full/sweep"),
                 dir_.path());
  EXPECT_EQ(sweep.exit_code, 1) << sweep.err;
  EXPECT_NE(sweep.err.find("run-0000: failed: cannot write run file"), std::string::npos)
      << sweep.err;
  for (const auto& entry : fs::recursive_directory_iterator(dir_ / "full")) {
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
  }
}

TEST_F(OutputTarget, RunAndSweepRemoveTemporariesOfDeadWritersOfThisHostOnly) {
  const std::string host = ThisHost();
  const std::string dead = "run.h5.tmp-" + host + "-" + std::to_string(DeadPid()) + "-3";
  const std::string alive = "run.h5.tmp-" + host + "-" + std::to_string(getpid()) + "-1";
  const std::string elsewhere = "run.h5.tmp-other-node-" + std::to_string(DeadPid()) + "-1";
  const std::string unrelated = "notes.tmp-x";
  fs::create_directories(dir_ / "out");
  for (const std::string& name : {dead, alive, elsewhere, unrelated}) {
    WriteFile(dir_ / "out" / name, "partial");
  }
  const auto r = Run("-o " + Quoted(dir_ / "out/run.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<std::string> kept = {alive, elsewhere, unrelated, "run.h5"};
  std::sort(kept.begin(), kept.end());
  EXPECT_EQ(Entries(dir_ / "out"), kept);

  const std::string dead_run = "run-0000.h5.tmp-" + host + "-" + std::to_string(DeadPid()) + "-1";
  const std::string dead_status =
      "summary.csv.tmp-" + host + "-" + std::to_string(DeadPid()) + "-2";
  fs::create_directories(dir_ / "sweep");
  WriteFile(dir_ / "sweep" / dead_run, "partial");
  WriteFile(dir_ / "sweep" / dead_status, "partial");
  WriteFile(dir_ / "s.yaml", "name: one\nscenario: base.yaml\nseeds: [1]\n");
  const auto sweep = RunCuresim(
      "sweep " + Quoted(dir_ / "s.yaml") + " -q -o " + Quoted(dir_ / "sweep") + " --index 0",
      dir_.path());
  ASSERT_EQ(sweep.exit_code, 0) << sweep.err;
  EXPECT_EQ(Entries(dir_ / "sweep"), std::vector<std::string>{"run-0000.h5"});
}

}  // namespace
}  // namespace curesim
