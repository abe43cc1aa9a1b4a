// The YAML front end under hostile input: every scenario, `--set` value, sweep and tolerance file
// ends in a result or an InputError with a position, quickly and in bounded memory. Each case is
// an input that once hung, exhausted memory or was silently read as something else.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "curesim/config/load.hpp"
#include "curesim/config/sweep_file.hpp"
#include "curesim/config/tolerances.hpp"
#include "support/command.hpp"
#include "support/config_helpers.hpp"
#include "support/test_directory.hpp"

namespace curesim::config {
namespace {

using testing::LoadErrors;
using testing::OverrideErrors;
using testing::SourcePath;
using testing::TestDirectory;
using testing::WriteFile;

std::string FileErrors(const std::string& path) {
  try {
    LoadScenarioFile(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

using testing::ToleranceErrors;

std::string SweepErrors(const std::filesystem::path& file, const std::string& text) {
  WriteFile(file, text);
  try {
    LoadSweepFile(file.string());
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(YamlFrontEnd, FlowCommaColonIsAnErrorNotAnEndlessStreamOfDocuments) {
  EXPECT_EQ(LoadErrors(",:"), "s.yaml:1:1: expected a single YAML document, found more than 16");
  EXPECT_EQ(OverrideErrors("name=,:"),
            "--set name=,::1:6: name: expected a single YAML document, found more than 16");
  EXPECT_EQ(ToleranceErrors(",:"),
            "t.yaml:1:1: expected a single YAML document, found more than 16");
}

TEST(YamlFrontEnd, ControlCharactersAreRejectedWithTheirPosition) {
  EXPECT_EQ(LoadErrors(std::string("\x2c\x20\x00\x00", 4)),
            "s.yaml:1:3: control character 0x00 is not allowed in YAML text");
  EXPECT_EQ(LoadErrors("name: a\nseed: 1\x01\n"),
            "s.yaml:2:8: control character 0x01 is not allowed in YAML text");
  EXPECT_EQ(OverrideErrors("name=a\x7f"),
            "--set name=a\x7f:1:7: name: control character 0x7f is not allowed in YAML text");
  // Tabs, line feeds and carriage returns are YAML's own.
  EXPECT_EQ(LoadErrors("name: a\r\nseed: 1\t# tab\r\n"), "(no error)");
}

TEST(YamlFrontEnd, AnchorsAndAliasesAreRejectedWithTheirPosition) {
  EXPECT_EQ(FileErrors(SourcePath("tests/fuzz/regressions/scenario/alias-bomb")),
            SourcePath("tests/fuzz/regressions/scenario/alias-bomb") +
                ":1:5: a0: anchors (&a0) and aliases are not supported; write the value out");
  EXPECT_EQ(LoadErrors("time: {t_end: *x}\n"),
            "s.yaml:1:15: time.t_end: aliases (*x) and anchors are not supported; write the value "
            "out");
  EXPECT_EQ(LoadErrors("time:\n  t_end: &end 5\n  control_dt: *end\n"),
            "s.yaml:2:10: time.t_end: anchors (&end) and aliases are not supported; write the "
            "value out");
  EXPECT_EQ(OverrideErrors("controller.schedule.t=[*a]"),
            "--set controller.schedule.t=[*a]:1:24: controller.schedule.t[0]: aliases (*a) and "
            "anchors are not supported; write the value out");
}

TEST(YamlFrontEnd, UnterminatedQuoteIsAnErrorAtTheOpeningQuote) {
  EXPECT_EQ(LoadErrors("name: \"abc\nseed: 1\n"),
            "s.yaml:1:7: name: unterminated quoted string: the closing \" is missing");
  EXPECT_EQ(LoadErrors("seed: 1\nname: 'it''s\n"),
            "s.yaml:2:7: name: unterminated quoted string: the closing ' is missing");
  EXPECT_EQ(LoadErrors("name: \"a\\\"\n"),
            "s.yaml:1:7: name: unterminated quoted string: the closing \" is missing");
  EXPECT_EQ(LoadErrors("\"name: 1\n"),
            "s.yaml:1:1: unterminated quoted string: the closing \" is missing");
  // Without a line break after it, yaml-cpp finds the end itself.
  EXPECT_EQ(OverrideErrors("name=\"abc"), "--set name=\"abc:1:10: name: illegal EOF in scalar");
  // Closed quotes, escapes included, read as before.
  EXPECT_EQ(LoadScenarioText("name: \"a\\\\\"\n", "s.yaml").name, "a\\");
  EXPECT_EQ(LoadScenarioText("name: 'it''s'\n", "s.yaml").name, "it's");
  EXPECT_EQ(LoadScenarioText("name: !!str \"x\"\n", "s.yaml").name, "x");
}

TEST(YamlFrontEnd, NestingDepthIsCappedAndNamesTheKey) {
  const std::string deep = "setpoint: " + std::string(40, '[') + std::string(40, ']');
  EXPECT_EQ(LoadErrors(deep),
            "s.yaml:1:42: setpoint[0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0]"
            "[0][0][0][0][0][0][0][0][0][0]: nested deeper than 32 levels");
}

TEST(YamlFrontEnd, NodeCountIsCapped) {
  std::string values = "controller:\n  schedule:\n    t: [";
  for (int i = 0; i < 100000; ++i) values += "0,";
  values += "0]\n";
  EXPECT_EQ(LoadErrors(values),
            "s.yaml:3:199995: controller.schedule.t[99993]: more than 100000 values; the document "
            "is too large");
}

TEST(YamlFrontEnd, TextSizeIsCapped) {
  const std::string big = "name: " + std::string((1 << 20) - 6, 'a');
  EXPECT_EQ(LoadErrors(big + "\n"), "s.yaml:1:1: is 1048577 bytes; at most 1048576");
  EXPECT_EQ(LoadScenarioText(big, "s.yaml").name.size(), (1u << 20) - 6);
  EXPECT_EQ(OverrideErrors("name=" + std::string(65537, 'a')).substr(0, 40),
            "--set name=aaaaaaaaaaaaaaaaaaaaaaaaaaaaa");
  EXPECT_NE(OverrideErrors("name=" + std::string(65537, 'a'))
                .find(":1:6: name: is 65537 bytes; at most 65536"),
            std::string::npos);
}

TEST(YamlFrontEnd, AVeryLongUnknownKeyIsListedNotMatched) {
  const std::string key(100000, 'q');
  // An explicit key: yaml-cpp refuses implicit keys above 1024 characters itself.
  const std::string errors = LoadErrors("time:\n  ? " + key + "\n  : 1\n");
  EXPECT_EQ(errors.substr(0, 17), "s.yaml:2:5: time.");
  EXPECT_NE(errors.find(": unknown key; expected one of: t_end, "), std::string::npos);
  // A short typo is still matched.
  EXPECT_EQ(LoadErrors("time:\n  t_ned: 5\n"),
            "s.yaml:2:3: time.t_ned: unknown key; did you mean 't_end'?");
}

TEST(YamlFrontEnd, EmptyOrCommentOnlyScenarioFileIsAnError) {
  TestDirectory dir("yaml-empty");
  WriteFile(dir / "empty.yaml", "");
  WriteFile(dir / "comment.yaml", "# nothing here\n\n");
  for (const char* name : {"empty.yaml", "comment.yaml"}) {
    const std::string path = (dir / name).string();
    EXPECT_EQ(FileErrors(path), path + ":1:1: scenario " + path + " is empty");
  }
  EXPECT_EQ(FileErrors("/dev/null"),
            "/dev/null: is not a regular file (a character device); expected a scenario file");
}

TEST(YamlFrontEnd, SweepFileAndItsBaseScenarioGoThroughTheSameFrontEnd) {
  TestDirectory dir("yaml-sweep");
  WriteFile(dir / "base.yaml", "name: base\n");
  EXPECT_EQ(
      SweepErrors(dir / "s.yaml", ",:"),
      (dir / "s.yaml").string() + ":1:1: expected a single YAML document, found more than 16");
  EXPECT_EQ(SweepErrors(dir / "s.yaml", "scenario: base.yaml\nset: {name: &n x}\n"),
            (dir / "s.yaml").string() +
                ":2:13: set.name: anchors (&n) and aliases are not supported; write the value out");
  EXPECT_EQ(SweepErrors(dir / "s.yaml", "scenario: \"base.yaml\nset: {name: x}\n"),
            (dir / "s.yaml").string() +
                ":1:11: scenario: unterminated quoted string: the closing \" is missing");
  WriteFile(dir / "empty.yaml", "# only a comment\n");
  EXPECT_EQ(SweepErrors(dir / "s.yaml", "scenario: empty.yaml\n"),
            (dir / "empty.yaml").string() + ":1:1: scenario " + (dir / "empty.yaml").string() +
                " is empty");
}

TEST(YamlFrontEnd, ToleranceFileGoesThroughTheSameFrontEnd) {
  EXPECT_EQ(ToleranceErrors("/a: &t {rtol: 1}\n/b: *t\n"),
            "t.yaml:1:5: /a: anchors (&t) and aliases are not supported; write the value out");
  EXPECT_EQ(ToleranceErrors("\"/a: {rtol: 1}\n"),
            "t.yaml:1:1: unterminated quoted string: the closing \" is missing");
  EXPECT_EQ(ToleranceErrors(std::string("/a: {rtol: 1}\0", 14)),
            "t.yaml:1:14: control character 0x00 is not allowed in YAML text");
}

}  // namespace
}  // namespace curesim::config
