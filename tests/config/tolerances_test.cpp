// The tolerance file of `curesim compare` (config/tolerances.hpp): entries, strictness with the
// exact `FILE:LINE:COL: path: message` text, and the committed file of the golden test.
#include "curesim/config/tolerances.hpp"

#include <gtest/gtest.h>

#include <string>

#include "support/config_helpers.hpp"

namespace curesim::config {
namespace {

using testing::ToleranceErrors;

TEST(Tolerances, ReadsEntriesAndLeavesWhatIsNotGivenUnset) {
  const ToleranceTable table = LoadToleranceText(
      "# comment\n"
      "/plant/temperature: {rtol: 1.0e-9, atol: 1.0e-6}\n"
      "/plant:\n"
      "  rtol: 1e-6\n"
      "/metrics@energy: {atol: 0}\n"
      "/: {rtol: 0.5}\n",
      "t.yaml");
  ASSERT_EQ(table.size(), 4u);
  EXPECT_EQ(table.at("/plant/temperature").rtol, 1e-9);
  EXPECT_EQ(table.at("/plant/temperature").atol, 1e-6);
  EXPECT_EQ(table.at("/plant").rtol, 1e-6);
  EXPECT_FALSE(table.at("/plant").atol);
  EXPECT_FALSE(table.at("/metrics@energy").rtol);
  EXPECT_EQ(table.at("/metrics@energy").atol, 0.0);
  EXPECT_EQ(table.at("/").rtol, 0.5);
}

TEST(Tolerances, EmptyFileIsAnEmptyTable) {
  EXPECT_TRUE(LoadToleranceText("", "t.yaml").empty());
  EXPECT_TRUE(LoadToleranceText("# nothing yet\n", "t.yaml").empty());
}

TEST(Tolerances, BadEntriesAreErrorsWithTheirPosition) {
  EXPECT_EQ(ToleranceErrors("/plant/cure: {rtol: -1}\n"),
            "t.yaml:1:21: /plant/cure.rtol = -1 must be >= 0");
  EXPECT_EQ(ToleranceErrors("/plant/cure: {rtol: .nan}\n"),
            "t.yaml:1:21: /plant/cure.rtol = .nan must be a finite number");
  EXPECT_EQ(ToleranceErrors("/plant/cure: {rtl: 1e-6}\n"),
            "t.yaml:1:15: /plant/cure.rtl: unknown key; did you mean 'rtol'?");
  EXPECT_EQ(ToleranceErrors("plant/cure: {rtol: 1e-6}\n"),
            "t.yaml:1:1: plant/cure: expected an absolute path: a dataset or group (/plant/cure, "
            "/plant), an attribute (/metrics@energy) or / for everything");
  EXPECT_EQ(ToleranceErrors("/x: {rtol: 1}\n/x: {atol: 1}\n"),
            "t.yaml:2:1: /x: duplicate path; first given at line 1, column 1");
  EXPECT_EQ(ToleranceErrors("/x: 1e-6\n"),
            "t.yaml:1:5: /x: expected a mapping {rtol: R, atol: A}, got '1e-6'");
  EXPECT_EQ(ToleranceErrors("/x: {}\n"), "t.yaml:1:5: /x: give rtol, atol or both");
  EXPECT_EQ(ToleranceErrors("[1, 2]\n"),
            "t.yaml:1:1: expected a mapping of paths to {rtol, atol}, got a sequence");
  EXPECT_EQ(ToleranceErrors("/x: {rtol: 1\n"), "t.yaml:2:1: end of map flow not found");
  // Every problem at once, in file order.
  EXPECT_EQ(ToleranceErrors("/a: {rtol: -1}\n/b: {atol: x}\n"),
            "t.yaml:1:12: /a.rtol = -1 must be >= 0\n"
            "t.yaml:2:12: /b.atol: expected a number, got 'x'");
}

TEST(Tolerances, MissingFileIsAnInputError) {
  EXPECT_THROW(LoadToleranceFile("/nonexistent/tolerances.yaml"), InputError);
}

TEST(Tolerances, TheGoldenTestsToleranceFileLoads) {
  const ToleranceTable table =
      LoadToleranceFile(testing::SourcePath("tests/golden/tolerances.yaml"));
  ASSERT_TRUE(table.contains("/"));
  EXPECT_TRUE(table.at("/").rtol && table.at("/").atol);
}

}  // namespace
}  // namespace curesim::config
