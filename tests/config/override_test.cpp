// `--set key.path=value` overrides: inserted into the document before validation, so they are
// checked exactly like file content, with positions inside the `--set` string.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "curesim/config/load.hpp"
#include "support/config_helpers.hpp"

namespace curesim::config {
namespace {

using testing::LoadErrors;
using testing::OverrideErrors;

Scenario Load(const std::string& text, const std::vector<std::string>& assignments) {
  std::vector<Override> overrides;
  for (const std::string& a : assignments) overrides.push_back({a});
  return LoadScenarioText(text, "s.yaml", overrides);
}

TEST(LoadOverrides, ReplaceAValueOfTheFile) {
  EXPECT_EQ(Load("setpoint: {cure: 0.5}\n", {"setpoint.cure=0.7"}).setpoint.cure, 0.7);
}

TEST(LoadOverrides, LaterOverrideWins) {
  EXPECT_EQ(Load("", {"setpoint.cure=0.7", "setpoint.cure=0.8"}).setpoint.cure, 0.8);
}

TEST(LoadOverrides, CreateMissingSections) {
  const Scenario s = Load("", {"controller.horizon.prediction=12", "estimator.type=perfect"});
  EXPECT_EQ(s.controller.horizon.prediction, 12);
  EXPECT_EQ(s.estimator.type, EstimatorType::kPerfect);
}

TEST(LoadOverrides, ValueIsParsedAsYaml) {
  const Scenario s =
      Load("", {"target.absorption={x: [0,1.4], eta: [1,0.5]}", "controller.schedule.t=[0, 5]",
                "controller.schedule.velocity=[0.2, 0.1]", "controller.schedule.power=[300, 300]",
                "name=a b"});
  EXPECT_EQ(s.target.absorption.x, (std::vector<double>{0.0, 1.4}));
  EXPECT_EQ(s.target.absorption.values, (std::vector<double>{1.0, 0.5}));
  EXPECT_EQ(s.controller.schedule.velocity, (std::vector<double>{0.2, 0.1}));
  EXPECT_EQ(s.name, "a b");
}

TEST(LoadOverrides, ReplaceOneKeyOfAProfileTable) {
  const std::string file = "target:\n  absorption:\n    x: [0, 0.7, 1.4]\n    eta: [1, 1, 1]\n";
  const Scenario s = Load(file, {"target.absorption.eta=[1, 0.6, 1]"});
  EXPECT_EQ(s.target.absorption.x, (std::vector<double>{0.0, 0.7, 1.4}));
  EXPECT_EQ(s.target.absorption.values, (std::vector<double>{1.0, 0.6, 1.0}));
}

TEST(LoadOverrides, ReplaceABadFileValueBeforeValidation) {
  EXPECT_EQ(Load("setpoint: {cure: high}\n", {"setpoint.cure=0.7"}).setpoint.cure, 0.7);
}

TEST(LoadOverrides, BadValueIsReportedInsideTheOverride) {
  EXPECT_EQ(OverrideErrors("setpoint.cure=abc"),
            "--set setpoint.cure=abc:1:15: setpoint.cure: expected a number, got 'abc'");
  EXPECT_EQ(OverrideErrors("actuator.velocity_max=-1"),
            "--set actuator.velocity_max=-1:1:23: actuator.velocity_max = -1 must be > 0");
  EXPECT_EQ(OverrideErrors("setpoint.cure="),
            "--set setpoint.cure=:1:15: setpoint.cure: expected a number, got null");
  EXPECT_EQ(OverrideErrors("target.absorption.eta=[1, 0, 1]",
                           "target:\n  absorption:\n    x: [0, 0.7, 1.4]\n    eta: [1, 1, 1]\n"),
            "--set target.absorption.eta=[1, 0, 1]:1:27: target.absorption.eta[1] = 0 must be > 0");
}

TEST(LoadOverrides, UnknownKeySuggestsTheNearestKey) {
  EXPECT_EQ(OverrideErrors("setpoint.cur=0.7"),
            "--set setpoint.cur=0.7:1:10: setpoint.cur: unknown key; did you mean 'cure'?");
  EXPECT_EQ(OverrideErrors("setpont.cure=0.7"),
            "--set setpont.cure=0.7:1:1: setpont: unknown key; did you mean 'setpoint'?");
}

TEST(LoadOverrides, KeyThroughAScalarIsATypeError) {
  EXPECT_EQ(OverrideErrors("name.x=1"),
            "--set name.x=1:1:1: name: expected a string, got a mapping");
}

TEST(LoadOverrides, CrossFieldRuleIsPlacedAtTheOverride) {
  EXPECT_EQ(OverrideErrors("time.control_dt=0.055"),
            "--set time.control_dt=0.055:1:17: time.control_dt = 0.055 must be an integer "
            "multiple of time.plant_dt = 0.01");
}

TEST(LoadOverrides, MalformedOverrideIsAnInputError) {
  EXPECT_EQ(OverrideErrors("setpoint.cure"),
            "--set setpoint.cure:1:1: expected KEY=VALUE, e.g. setpoint.cure=0.7");
  EXPECT_EQ(OverrideErrors("=0.7"),
            "--set =0.7:1:1: empty key; expected KEY=VALUE, e.g. setpoint.cure=0.7");
  EXPECT_EQ(OverrideErrors("setpoint..cure=1"),
            "--set setpoint..cure=1:1:10: empty key in 'setpoint..cure'");
  EXPECT_EQ(OverrideErrors("setpoint.=1"), "--set setpoint.=1:1:10: empty key in 'setpoint.'");
  EXPECT_EQ(OverrideErrors("setpoint.cure=[1,"),
            "--set setpoint.cure=[1,:1:18: setpoint.cure: end of sequence flow not found");
}

TEST(LoadOverrides, FileErrorsComeFirstThenEachOverrideInOrder) {
  EXPECT_EQ(LoadErrors("setpoint: {cure: 2}\n",
                       {{"actuator.velocity_max=0"}, {"seed=-3"}, {"time.t_ned=1"}}),
            "s.yaml:1:18: setpoint.cure = 2 must be in [0, 0.99]\n"
            "--set actuator.velocity_max=0:1:23: actuator.velocity_max = 0 must be > 0\n"
            "--set seed=-3:1:6: seed = -3 must be >= 0\n"
            "--set time.t_ned=1:1:6: time.t_ned: unknown key; did you mean 't_end'?");
}

}  // namespace
}  // namespace curesim::config
