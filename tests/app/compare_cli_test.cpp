// `curesim compare` end to end: exit codes 0 within tolerance, 1 differs, 2 error (as diff and
// h5diff), the table on stdout, --json, and errors on stderr.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/command.hpp"
#include "support/test_directory.hpp"

namespace curesim {
namespace {

namespace fs = std::filesystem;
using testing::RunCuresim;
using testing::ShellWord;
using testing::WriteFile;

// Two short runs of one scenario (a.h5, b.h5) and one with another reaction enthalpy (c.h5).
class CompareCli : public ::testing::Test {
 protected:
  void SetUp() override {
    WriteFile(dir_ / "s.yaml", "name: s\ntime: {t_end: 0.5}\ntarget: {cells: 20}\n");
    for (const auto& [file, extra] : {std::pair{"a.h5", ""}, std::pair{"b.h5", ""},
                                      std::pair{"c.h5", " --set material.enthalpy=8.1e4"}}) {
      const auto r = RunCuresim("run " + ShellWord(dir_ / "s.yaml") + " -o " +
                                    ShellWord(dir_ / file) + " --quiet" + extra,
                                dir_.path());
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
  }

  testing::CommandResult Compare(const std::string& arguments) const {
    return RunCuresim("compare " + arguments, dir_.path());
  }

  const testing::TestDirectory dir_{
      std::string("compare-cli-") +
      ::testing::UnitTest::GetInstance()->current_test_info()->name()};
};

TEST_F(CompareCli, SameRunExitsZero) {
  const auto r = Compare(ShellWord(dir_ / "a.h5") + " " + ShellWord(dir_ / "b.h5"));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("within tolerance"), std::string::npos) << r.out;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST_F(CompareCli, DifferentRunExitsOneAndSaysWhere) {
  const auto r = Compare(ShellWord(dir_ / "a.h5") + " " + ShellWord(dir_ / "c.h5"));
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_TRUE(r.err.empty()) << "differing is a result, not an error: " << r.err;
  EXPECT_NE(r.out.find("DIFFERS  /plant/temperature "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("DIFFERS: "), std::string::npos) << r.out;
}

TEST_F(CompareCli, LooseTolerancesFromTheCommandLineOrAFilePass) {
  // The enthalpy changes temperatures only: loosen them, and the scenario text (a string) still
  // differs; the same two files compared with themselves pass under any tolerance.
  EXPECT_EQ(
      Compare(ShellWord(dir_ / "c.h5") + " " + ShellWord(dir_ / "c.h5") + " --rtol 0 --atol 0")
          .exit_code,
      0);
  WriteFile(dir_ / "loose.yaml", "/: {rtol: 0.1}\n");
  const auto r = Compare(ShellWord(dir_ / "a.h5") + " " + ShellWord(dir_ / "c.h5") +
                         " --tolerances " + ShellWord(dir_ / "loose.yaml"));
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_EQ(r.out.find("DIFFERS  /plant/temperature "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("DIFFERS  /input/scenario  line "), std::string::npos) << r.out;
}

TEST_F(CompareCli, JsonGoesToStdout) {
  const auto r = Compare(ShellWord(dir_ / "a.h5") + " " + ShellWord(dir_ / "b.h5") + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("{\n  \"format\": \"curesim-compare\",\n  \"version\": 1,", 0), 0u)
      << r.out;
  EXPECT_NE(r.out.find("\"verdict\": \"within_tolerance\""), std::string::npos);
}

TEST_F(CompareCli, ErrorsExitTwoWithTheFileNamed) {
  const auto missing = Compare(ShellWord(dir_ / "a.h5") + " " + ShellWord(dir_ / "nope.h5"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("nope.h5: no such file"), std::string::npos) << missing.err;
  EXPECT_TRUE(missing.out.empty()) << missing.out;

  const auto not_hdf5 = Compare(ShellWord(dir_ / "s.yaml") + " " + ShellWord(dir_ / "a.h5"));
  EXPECT_EQ(not_hdf5.exit_code, 2);
  EXPECT_NE(not_hdf5.err.find("s.yaml: not an HDF5 file"), std::string::npos) << not_hdf5.err;

  WriteFile(dir_ / "bad.yaml", "/plant/cure: {rtol: -1}\n");
  const auto bad = Compare(ShellWord(dir_ / "a.h5") + " " + ShellWord(dir_ / "b.h5") +
                           " --tolerances " + ShellWord(dir_ / "bad.yaml"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.yaml:1:21: /plant/cure.rtol = -1 must be >= 0"), std::string::npos)
      << bad.err;

  const auto no_file = Compare(ShellWord(dir_ / "a.h5") + " " + ShellWord(dir_ / "b.h5") +
                               " --tolerances " + ShellWord(dir_ / "absent.yaml"));
  EXPECT_EQ(no_file.exit_code, 2);

  EXPECT_EQ(
      Compare(ShellWord(dir_ / "a.h5") + " " + ShellWord(dir_ / "b.h5") + " --rtol -1").exit_code,
      2);
  EXPECT_EQ(
      Compare(ShellWord(dir_ / "a.h5") + " " + ShellWord(dir_ / "b.h5") + " --atol nan").exit_code,
      2);
  EXPECT_EQ(Compare(ShellWord(dir_ / "a.h5")).exit_code, 2);
  EXPECT_EQ(
      Compare(ShellWord(dir_ / "a.h5") + " " + ShellWord(dir_ / "b.h5") + " --rtol x").exit_code,
      2);
}

}  // namespace
}  // namespace curesim
