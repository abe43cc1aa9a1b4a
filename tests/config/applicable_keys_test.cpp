// Keys are checked where they apply: the open-loop velocity and power (constant or scheduled)
// against the actuator's limits when the controller is open_loop, and not at all when it is not;
// and each physical input within a range that makes sense, with the loader's position.
#include <gtest/gtest.h>

#include <string>

#include "curesim/config/load.hpp"
#include "curesim/config/scenario.hpp"
#include "support/config_helpers.hpp"

namespace curesim::config {
namespace {

using testing::LoadErrors;
using testing::OverrideErrors;
using testing::SourcePath;

std::string FileErrors(const std::string& scenario, const std::vector<Override>& overrides) {
  try {
    LoadScenarioFile(SourcePath(scenario), overrides);
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ApplicableKeys, OpenLoopVelocityAboveTheActuatorMaximumIsAnError) {
  EXPECT_EQ(LoadErrors("controller:\n  velocity: 0.3\n"),
            "s.yaml:2:13: controller.velocity = 0.3 must be <= actuator.velocity_max = 0.2");
  EXPECT_EQ(LoadErrors("actuator: {velocity_min: 0.05}\ncontroller: {velocity: 0.01}\n"),
            "s.yaml:2:24: controller.velocity = 0.01 must be >= actuator.velocity_min = 0.05");
  EXPECT_EQ(LoadErrors("controller:\n  schedule: {t: [0, 5], velocity: [0.2, 0.25], power: [300, "
                       "300]}\n"),
            "s.yaml:2:41: controller.schedule.velocity[1] = 0.25 must be <= "
            "actuator.velocity_max = 0.2");
  EXPECT_EQ(LoadErrors("controller:\n  velocity: 0.2\n"), "(no error)");
}

TEST(ApplicableKeys, OpenLoopValuesAreNotCheckedForTheMpc) {
  // uniform-low runs the MPC: a lower lamp power or speed needs no edit of the unused open-loop
  // values (controller.power 300, controller.velocity 0.2).
  EXPECT_EQ(FileErrors("scenarios/uniform-low.yaml", {{"source.power_max=200"}}), "(no error)");
  EXPECT_EQ(FileErrors("scenarios/uniform-low.yaml", {{"actuator.velocity_max=0.15"}}),
            "(no error)");
  EXPECT_EQ(FileErrors("scenarios/uniform-low.yaml",
                       {{"controller.schedule.t=[0, 1]"}, {"controller.schedule.velocity=[1]"}}),
            "(no error)");
  // The same lamp with the open loop: the value applies and is checked (its default, so the
  // message has the file and no line).
  EXPECT_EQ(FileErrors("scenarios/uniform-low.yaml",
                       {{"source.power_max=200"}, {"controller.type=open_loop"}}),
            SourcePath("scenarios/uniform-low.yaml") +
                ": controller.power = 300 must be <= source.power_max = 200");
}

TEST(PhysicalRanges, InputsOutsideAMeaningfulRangeAreRefusedWithTheirPosition) {
  EXPECT_EQ(OverrideErrors("source.power_max=1.0e300"),
            "--set source.power_max=1.0e300:1:18: source.power_max = 1.0e300 must be in (0, "
            "10000]");
  EXPECT_EQ(OverrideErrors("source.distance=1.0e-9"),
            "--set source.distance=1.0e-9:1:17: source.distance = 1.0e-9 must be in [0.001, 10]");
  EXPECT_EQ(OverrideErrors("material.ambient_temperature=1.0e6"),
            "--set material.ambient_temperature=1.0e6:1:30: material.ambient_temperature = "
            "1.0e6 must be in [100, 1000]");
  EXPECT_EQ(OverrideErrors("material.monomer_initial=1e30"),
            "--set material.monomer_initial=1e30:1:26: material.monomer_initial = 1e30 must be in "
            "(0, 1e+05]");
}

}  // namespace
}  // namespace curesim::config
