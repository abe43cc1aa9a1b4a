// The panel's keys: target.width and cells_across, the absorption map, actuator.path, and the
// rules that tie them together.
#include <gtest/gtest.h>

#include <string>

#include "curesim/config/load.hpp"
#include "support/config_helpers.hpp"

namespace curesim::config {
namespace {

using testing::LoadErrors;

// A 0.4 x 0.2 m panel of 40 x 20 cells scanned in three passes, with `target` (the absorption)
// and `path` keys added.
std::string Panel(const std::string& target = "", const std::string& path =
                                                      "first: 0.05, "
                                                      "spacing: 0.05, "
                                                      "count: 3") {
  return "actuator: {x_start: 0.1, x_end: 0.3, path: {" + path + "}}\n" +
         "target:\n  length: 0.4\n  cells: 40\n  width: 0.2\n  cells_across: 20\n" + target;
}
const std::string kPanel = Panel();

TEST(PanelConfig, AMapReadsRowByRowAndRoundTrips) {
  const Scenario s = LoadScenarioText(Panel("  absorption:\n    x: [0.0, 0.4]\n"
                                            "    y: [0.0, 0.1, 0.2]\n"
                                            "    eta: [[1, 2], [3, 4], [5, 6]]\n"),
                                      "s.yaml", {});
  EXPECT_EQ(s.target.absorption.y, (std::vector<double>{0.0, 0.1, 0.2}));
  EXPECT_EQ(s.target.absorption.values, (std::vector<double>{1, 2, 3, 4, 5, 6}));
  const Scenario again = LoadScenarioText(ScenarioToYaml(s), "again.yaml", {});
  EXPECT_EQ(testing::Flatten(again), testing::Flatten(s));
}

TEST(PanelConfig, AMapNeedsRowsOfEqualLengthAndOneRowPerY) {
  const auto map = [](const std::string& rest) {
    return Panel("  absorption:\n    x: [0.0, 0.4]\n" + rest);
  };
  EXPECT_EQ(LoadErrors(map("    y: [0.0, 0.2]\n    eta: [[1, 2], [3]]\n")),
            "s.yaml:10:19: target.absorption.eta[1]: has 1 entries but row 0 has 2");
  EXPECT_EQ(LoadErrors(map("    y: [0.0, 0.1, 0.2]\n    eta: [[1, 2], [3, 4]]\n")),
            "s.yaml:10:10: target.absorption.eta: has 4 entries but a map of 3 rows "
            "(target.absorption.y) of 2 (target.absorption.x) needs 6");
  EXPECT_EQ(LoadErrors(map("    y: [0.0, 0.3]\n    eta: [[1, 2], [3, 4]]\n")),
            "s.yaml:9:14: target.absorption.y[1] = 0.3 must be in [0, target.width = 0.2]");
  EXPECT_EQ(LoadErrors(map("    y: [0.0, 0.2]\n    eta: [1, 2]\n")),
            "s.yaml:10:11: target.absorption.eta[0]: expected a row (a sequence of numbers), got "
            "'1'\n"
            "s.yaml:10:14: target.absorption.eta[1]: expected a row (a sequence of numbers), got "
            "'2'");
}

TEST(PanelConfig, ThePathIsGivenOneWayAndLiesOnThePanel) {
  EXPECT_EQ(LoadErrors(Panel("", "count: 3, y: [0.05]")),
            "s.yaml:1:58: actuator.path.y: and actuator.path.count = 3 both give the passes; give "
            "one of them");
  EXPECT_EQ(
      LoadErrors(Panel("", "first: 0.05, spacing: 0.08, count: 3")),
      "s.yaml:1:67: actuator.path.spacing: puts pass 2 at y = 0.21000000000000002, outside [0, "
      "target.width = 0.2]");
  EXPECT_EQ(LoadErrors("actuator: {path: {y: [0.002, 0.008]}}\n"),
            "s.yaml:1:18: actuator.path: has 2 passes but the panel has one cell across; set "
            "target.cells_across");
  EXPECT_EQ(LoadErrors("actuator: {path: {first: 0.002}}\n"),
            "s.yaml:1:26: actuator.path.first: is given but actuator.path.count = 0; set the "
            "number of passes");
  EXPECT_EQ(LoadErrors(Panel("", "y: [0.05, 0.25]")),
            "s.yaml:1:55: actuator.path.y[1] = 0.25 must be in [0, target.width = 0.2]");
  EXPECT_EQ(LoadErrors(Panel("", "y: [0.05, 0.05]")),
            "s.yaml:1:55: actuator.path.y[1] = 0.05 repeats the pass before it");
  EXPECT_EQ(LoadErrors(kPanel), "(no error)");
}

TEST(PanelConfig, APanelNeedsTheBlocksThatWorkOnIt) {
  EXPECT_EQ(LoadErrors(kPanel + "estimator: {type: dekf}\n"), "(no error)");
  EXPECT_EQ(LoadErrors(kPanel + "controller: {type: mpc}\n"), "(no error)");
  EXPECT_EQ(LoadErrors(kPanel + "controller: {type: rule_based}\n"),
            "s.yaml:7:20: controller.type: must be open_loop or the tracking mpc on a panel with "
            "cells across (target.cells_across = 20)");
  EXPECT_EQ(LoadErrors(kPanel + "controller: {type: mpc, mpc: {formulation: paper}}\n"),
            "s.yaml:7:44: controller.mpc.formulation: must be open_loop or the tracking mpc on a "
            "panel with cells across (target.cells_across = 20)");
}

TEST(PanelConfig, TheMetricsMarginLeavesPartOfTheScan) {
  // The scan 0.1-0.3 m, passes 0.05-0.15 m: a margin must leave cells along and across.
  EXPECT_EQ(LoadErrors(kPanel + "setpoint: {margin: 0.049}\n"), "(no error)");
  EXPECT_EQ(LoadErrors(kPanel + "setpoint: {margin: 0.06}\n"),
            "s.yaml:7:20: setpoint.margin = 0.06 leaves no row between the first and last pass: "
            "must be <= their distance / 2 = 0.05000000000000001");
  EXPECT_EQ(LoadErrors(kPanel + "setpoint: {margin: 0.1}\n"),
            "s.yaml:7:20: setpoint.margin = 0.1 leaves nothing of the scan: must be < "
            "(actuator.x_end - actuator.x_start) / 2");
}

TEST(PanelConfig, TheFtcsBoundCountsConductionAcross) {
  // dx = dy = 0.01 m: the bound on lambda halves against the strip's 2.98e5 W/(m K), to
  // (rho_c / dt - h) / (4 / dx^2) = 1.49e5; at 1.6e5 plant_dt must be <= 0.00931 s.
  const std::string panel = "target: {width: 0.2, cells_across: 20}\n";
  EXPECT_EQ(LoadErrors("material: {conductivity: 2.9e5}\n"), "(no error)");  // a strip
  const std::string refused = LoadErrors(panel + "material: {conductivity: 1.6e5}\n");
  EXPECT_NE(refused.find("time.plant_dt = 0.01 must be <= 0.009311918"), std::string::npos)
      << refused;
  EXPECT_NE(refused.find("(1 / dx^2 + 1 / dy^2)"), std::string::npos) << refused;
  EXPECT_EQ(LoadErrors(panel + "material: {conductivity: 1.4e5}\n"), "(no error)");
}

}  // namespace
}  // namespace curesim::config
