// Cross-field rules of ValidateScenario, on scenarios built in code, and ResolvedOutputPath.
#include "curesim/config/scenario.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace curesim::config {
namespace {

// "key.path message" per issue, joined with newlines: one string to compare exactly.
std::string Issues(const Scenario& s) {
  std::string out;
  for (const ConfigIssue& issue : ValidateScenario(s)) {
    out += (out.empty() ? "" : "\n") + issue.key_path + " " + issue.message;
  }
  return out;
}

TEST(ValidateScenario, DefaultsAreValid) { EXPECT_EQ(Issues(Scenario{}), ""); }

TEST(ValidateScenario, ControlPeriodIsAnIntegerMultipleOfPlantStep) {
  Scenario s;
  s.time.plant_dt = 0.01;
  s.time.control_dt = 0.07;  // 7.000000000000001 plant steps: within the relative tolerance
  EXPECT_EQ(Issues(s), "");
  s.time.control_dt = 0.055;
  EXPECT_EQ(Issues(s),
            "time.control_dt = 0.055 must be an integer multiple of time.plant_dt = 0.01");
  s.time.control_dt = 0.005;  // shorter than one plant step
  EXPECT_EQ(Issues(s),
            "time.control_dt = 0.005 must be an integer multiple of time.plant_dt = 0.01");
}

TEST(ValidateScenario, EndTimeCoversAtLeastOneControlPeriod) {
  Scenario s;
  s.time.t_end = 0.04;
  EXPECT_EQ(Issues(s), "time.t_end = 0.04 must be >= time.control_dt = 0.05");
  s.time.t_end = 0.05;
  EXPECT_EQ(Issues(s), "");
}

TEST(ValidateScenario, ScanRunsForwardInsideThePanel) {
  Scenario s;
  s.actuator.x_start = 1.2;
  EXPECT_EQ(Issues(s), "actuator.x_start = 1.2 must be < actuator.x_end = 1.2");
  s.actuator.x_start = 0.2;
  s.actuator.x_end = 1.5;
  EXPECT_EQ(Issues(s), "actuator.x_end = 1.5 must be <= target.length = 1.4");
  s.actuator.x_end = 1.4;
  EXPECT_EQ(Issues(s), "");
}

TEST(ValidateScenario, DekfCellsGroupWholePlantCells) {
  Scenario s;
  s.estimator.type = EstimatorType::kDekf;
  EXPECT_EQ(DekfCellGroup(s), 1);  // 1 cm cells, 1 cm filter cells
  s.target.cells = 1400;           // 1 mm
  EXPECT_EQ(DekfCellGroup(s), 10);
  EXPECT_EQ(Issues(s), "");
  s.target.cells = 70;  // 2 cm: never coarser than one filter cell per plant cell
  EXPECT_EQ(DekfCellGroup(s), 1);
  s.target.cells = 700;                // 2 mm, in groups of 5
  s.estimator.dekf.cell_size = 0.006;  // 3 plant cells: 700 is not a multiple
  EXPECT_EQ(DekfCellGroup(s), 3);
  EXPECT_EQ(Issues(s),
            "estimator.dekf.cell_size = 0.006 groups 3 plant cells per filter cell (dx = "
            "target.length / target.cells = 0.002), which must divide target.cells = 700");
  s.estimator.type = EstimatorType::kPerfect;  // no filter, no rule
  EXPECT_EQ(Issues(s), "");
}

TEST(ValidateScenario, MinimumVelocityAtMostMaximum) {
  Scenario s;
  s.actuator.velocity_min = 0.3;
  EXPECT_EQ(Issues(s), "actuator.velocity_min = 0.3 must be <= actuator.velocity_max = 0.2");
}

TEST(ValidateScenario, ControlHorizonAtMostPredictionHorizon) {
  Scenario s;
  s.controller.horizon.control = 9;
  EXPECT_EQ(Issues(s),
            "controller.horizon.control = 9 must be <= controller.horizon.prediction = 8");
}

TEST(ValidateScenario, AbsorptionTableHasMatchingLengthsAndAtLeastTwoPoints) {
  Scenario s;
  s.target.absorption = {{0.0, 0.7, 1.4}, {1.0, 0.5}};
  EXPECT_EQ(Issues(s), "target.absorption.eta has 2 entries but target.absorption.x has 3");
  s.target.absorption = {{0.7}, {1.0}};
  EXPECT_EQ(Issues(s), "target.absorption a table needs at least 2 points, got 1");
  s.target.absorption = {{}, {}};
  EXPECT_EQ(Issues(s), "target.absorption a table needs at least 2 points, got 0");
}

TEST(ValidateScenario, AbsorptionTableLiesOnThePanelAndIsSorted) {
  Scenario s;
  s.target.absorption = {{-0.1, 0.7, 0.7, 1.5}, {1.0, 1.0, 0.5, 0.5}};
  EXPECT_EQ(Issues(s),
            "target.absorption.x[0] = -0.1 must be in [0, target.length = 1.4]\n"
            "target.absorption.x[3] = 1.5 must be in [0, target.length = 1.4]\n"
            "target.absorption.x[2] = 0.7 must be > target.absorption.x[1] = 0.7 "
            "(strictly increasing)");
}

TEST(ValidateScenario, ScheduleVectorsAreAllEmptyOrOfEqualLength) {
  Scenario s;
  s.controller.schedule = {{0.0, 5.0}, {0.2, 0.1}, {300.0, 300.0}};
  EXPECT_EQ(Issues(s), "");
  s.controller.schedule = {{0.0, 5.0}, {0.2}, {300.0, 300.0}};
  EXPECT_EQ(Issues(s),
            "controller.schedule t, velocity and power must have the same length, got 2, 1 and 2");
  s.controller.schedule = {{}, {}, {300.0}};
  EXPECT_EQ(Issues(s),
            "controller.schedule t, velocity and power must have the same length, got 0, 0 and 1");
}

TEST(ValidateScenario, ScheduleTimesStrictlyIncrease) {
  Scenario s;
  s.controller.schedule = {{0.0, 5.0, 4.0}, {0.2, 0.1, 0.1}, {300.0, 300.0, 0.0}};
  EXPECT_EQ(Issues(s),
            "controller.schedule.t[2] = 4 must be > controller.schedule.t[1] = 5 "
            "(strictly increasing)");
}

TEST(ValidateScenario, OpenLoopPowerAtMostThePowerMaximum) {
  Scenario s;
  s.controller.power = 301.0;
  EXPECT_EQ(Issues(s), "controller.power = 301 must be <= source.power_max = 300");
  s.controller.power = 300.0;
  s.controller.schedule = {{0.0, 1.0}, {0.2, 0.2}, {300.0, 350.0}};
  EXPECT_EQ(Issues(s), "controller.schedule.power[1] = 350 must be <= source.power_max = 300");
}

TEST(ValidateScenario, PlantStepWithinFtcsStabilityLimit) {
  // dt_max = rho_c / (2 lambda / dx^2 + h) = 5.96e7 / (2 * 800 / 1e-4 + 4e5) = 3.634... s; with
  // conductivity 8e5 it is 5.96e7 / (1.6e10 + 4e5) = 0.0037249... s, below the 0.01 s plant step.
  Scenario s;
  s.material.conductivity = 8.0e5;
  s.time.plant_dt = 0.01;
  s.time.control_dt = 0.05;
  EXPECT_EQ(Issues(s),
            "time.plant_dt = 0.01 must be <= 0.0037249068773280666 for FTCS stability: plant_dt * "
            "(2 * conductivity / dx^2 + heat_loss) / heat_capacity <= 1, dx = target.length / "
            "target.cells = 0.01");
  s.time.plant_dt = 0.0037;
  s.time.control_dt = 0.037;
  EXPECT_EQ(Issues(s), "");
}

TEST(ScenarioOutputPath, DefaultsToResultsDirectoryAndScenarioName) {
  Scenario s;
  s.name = "uneven";
  EXPECT_EQ(ResolvedOutputPath(s), "results/uneven.h5");
  s.output.path = "out/run.h5";
  EXPECT_EQ(ResolvedOutputPath(s), "out/run.h5");
}

}  // namespace
}  // namespace curesim::config
