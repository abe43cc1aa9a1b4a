// Strict loading of scenario text: defaults, and one test per class of error with the exact
// `FILE:LINE:COL: key.path: message` text the user sees.
#include "curesim/config/load.hpp"

#include <gtest/gtest.h>

#include <string>

#include "support/config_helpers.hpp"

namespace curesim::config {
namespace {

using testing::Flatten;
using testing::LoadErrors;

TEST(LoadScenario, OmittedKeysTakeTheDefaults) {
  Scenario expected;
  expected.setpoint.cure = 0.7;
  EXPECT_EQ(Flatten(LoadScenarioText("setpoint: {cure: 0.7}\n", "s.yaml")), Flatten(expected));
}

TEST(LoadScenario, EmptyTextAndEmptySectionsGiveTheDefaults) {
  EXPECT_EQ(Flatten(LoadScenarioText("", "s.yaml")), Flatten(Scenario{}));
  EXPECT_EQ(Flatten(LoadScenarioText("# only a comment\n", "s.yaml")), Flatten(Scenario{}));
  EXPECT_EQ(Flatten(LoadScenarioText("time:\ncontroller:\n", "s.yaml")), Flatten(Scenario{}));
}

TEST(LoadScenario, ReadsEveryKindOfField) {
  const Scenario s = LoadScenarioText(
      "name: 42\n"
      "seed: 7\n"
      "target: {cells: 70, absorption: 0.8}\n"
      "material: {bleaching: false, enthalpy: 7.5e4}\n"
      "estimator: {type: perfect}\n"
      "controller:\n"
      "  schedule: {t: [0, 5], velocity: [0.2, 0.1], power: [300, 250.5]}\n"
      "output: {path: \"out/a.h5\"}\n",
      "s.yaml");
  EXPECT_EQ(s.name, "42");
  EXPECT_EQ(s.seed, 7);
  EXPECT_EQ(s.target.cells, 70);
  EXPECT_EQ(s.target.absorption.x, std::vector<double>{});
  EXPECT_EQ(s.target.absorption.values, std::vector<double>{0.8});
  EXPECT_FALSE(s.material.bleaching);
  EXPECT_EQ(s.material.enthalpy, 7.5e4);
  EXPECT_EQ(s.controller.schedule.t, (std::vector<double>{0.0, 5.0}));
  EXPECT_EQ(s.controller.schedule.power, (std::vector<double>{300.0, 250.5}));
  EXPECT_EQ(s.output.path, "out/a.h5");
}

TEST(LoadScenario, UnknownKeySuggestsTheNearestKeyOfItsLevel) {
  EXPECT_EQ(LoadErrors("time:\n  t_ned: 5\n"),
            "s.yaml:2:3: time.t_ned: unknown key; did you mean 't_end'?");
  EXPECT_EQ(LoadErrors("controler:\n  type: open_loop\n"),
            "s.yaml:1:1: controler: unknown key; did you mean 'controller'?");
}

TEST(LoadScenario, UnknownKeyFarFromEveryKeyListsTheValidOnes) {
  EXPECT_EQ(LoadErrors("time:\n  duration: 5\n"),
            "s.yaml:2:3: time.duration: unknown key; expected one of: t_end, plant_dt, control_dt");
}

TEST(LoadScenario, DuplicateKeyIsReportedAtItsSecondOccurrence) {
  EXPECT_EQ(LoadErrors("setpoint:\n  cure: 0.5\n  cure: 0.7\n"),
            "s.yaml:3:3: setpoint.cure: duplicate key; first given at line 2, column 3");
  EXPECT_EQ(LoadErrors("time: {t_end: 5}\ntime: {t_end: 6}\n"),
            "s.yaml:2:1: time: duplicate key; first given at line 1, column 1");
}

TEST(LoadScenario, KeysArePlainStrings) {
  EXPECT_EQ(LoadErrors("time:\n  ? [t_end]\n  : 5\n"),
            "s.yaml:2:5: time: keys must be plain strings");
}

TEST(LoadScenario, StringWhereANumberIsExpected) {
  EXPECT_EQ(LoadErrors("setpoint:\n  cure: high\n"),
            "s.yaml:2:9: setpoint.cure: expected a number, got 'high'");
  EXPECT_EQ(LoadErrors("setpoint:\n  cure: \"0.5\"\n"),
            "s.yaml:2:9: setpoint.cure: expected a number, got the string \"0.5\"");
  EXPECT_EQ(LoadErrors("setpoint:\n  cure: true\n"),
            "s.yaml:2:9: setpoint.cure: expected a number, got 'true'");
}

TEST(LoadScenario, EmptyValueIsNullNotADefault) {
  EXPECT_EQ(LoadErrors("setpoint:\n  cure:\n"),
            "s.yaml:2:3: setpoint.cure: expected a number, got null");
  EXPECT_EQ(LoadErrors("setpoint:\n  cure: ~\n"),
            "s.yaml:2:9: setpoint.cure: expected a number, got null");
}

TEST(LoadScenario, SequenceWhereAMappingIsExpected) {
  EXPECT_EQ(LoadErrors("time: [1, 2]\n"), "s.yaml:1:7: time: expected a mapping, got a sequence");
  EXPECT_EQ(LoadErrors("- 1\n- 2\n"), "s.yaml:1:1: expected a mapping of keys, got a sequence");
}

TEST(LoadScenario, StringFieldRejectsNonScalars) {
  EXPECT_EQ(LoadErrors("name: [a, b]\n"), "s.yaml:1:7: name: expected a string, got a sequence");
}

TEST(LoadScenario, IntegerFieldsRejectFractionsAndNumbersInText) {
  EXPECT_EQ(LoadErrors("target:\n  cells: 140.5\n"),
            "s.yaml:2:10: target.cells: expected an integer, got '140.5'");
  EXPECT_EQ(LoadErrors("seed: 1.0\n"), "s.yaml:1:7: seed: expected an integer, got '1.0'");
  EXPECT_EQ(LoadErrors("seed: 99999999999999999999\n"),
            "s.yaml:1:7: seed = 99999999999999999999 does not fit in a 64-bit integer");
}

TEST(LoadScenario, BooleanIsOnlyTrueOrFalse) {
  EXPECT_EQ(LoadErrors("material:\n  bleaching: yes\n"),
            "s.yaml:2:14: material.bleaching: expected true or false, got 'yes'");
  EXPECT_EQ(LoadErrors("material:\n  bleaching: no\n"),
            "s.yaml:2:14: material.bleaching: expected true or false, got 'no'");
  EXPECT_EQ(LoadErrors("material:\n  bleaching: 1\n"),
            "s.yaml:2:14: material.bleaching: expected true or false, got '1'");
  EXPECT_EQ(LoadErrors("material:\n  bleaching: \"true\"\n"),
            "s.yaml:2:14: material.bleaching: expected true or false, got the string \"true\"");
  EXPECT_TRUE(LoadScenarioText("material: {bleaching: true}", "s.yaml").material.bleaching);
}

TEST(LoadScenario, NonFiniteNumbersAreRejected) {
  EXPECT_EQ(LoadErrors("material:\n  enthalpy: .nan\n  heat_loss: .inf\n  conductivity: -.inf\n"),
            "s.yaml:2:13: material.enthalpy = .nan must be a finite number\n"
            "s.yaml:3:14: material.heat_loss = .inf must be a finite number\n"
            "s.yaml:4:17: material.conductivity = -.inf must be a finite number");
  EXPECT_EQ(LoadErrors("material:\n  enthalpy: 1e999\n"),
            "s.yaml:2:13: material.enthalpy = 1e999 is outside the range of a double");
}

TEST(LoadScenario, ValueOutsideItsBoundsStatesTheBound) {
  EXPECT_EQ(LoadErrors("actuator:\n  velocity_max: -1\n"),
            "s.yaml:2:17: actuator.velocity_max = -1 must be > 0");
  EXPECT_EQ(LoadErrors("actuator:\n  velocity_min: -0.1\n"),
            "s.yaml:2:17: actuator.velocity_min = -0.1 must be >= 0");
  EXPECT_EQ(LoadErrors("material:\n  quantum_yield: 1.5\n"),
            "s.yaml:2:18: material.quantum_yield = 1.5 must be in (0, 1]");
  EXPECT_EQ(LoadErrors("source: {wavelength: 1.0e-3}\n"),
            "s.yaml:1:22: source.wavelength = 1.0e-3 must be in [1e-07, 1e-06]");
  EXPECT_EQ(LoadErrors("target:\n  cells: 1\n"),
            "s.yaml:2:10: target.cells = 1 must be in [2, 100000]");
  EXPECT_EQ(LoadErrors("seed: -1\n"), "s.yaml:1:7: seed = -1 must be >= 0");
  EXPECT_EQ(
      LoadErrors("controller:\n  schedule: {t: [0, 1], velocity: [0.1, -0.2], power: [1, 1]}\n"),
      "s.yaml:2:41: controller.schedule.velocity[1] = -0.2 must be >= 0");
  // The bounds themselves are admissible.
  EXPECT_EQ(LoadErrors("material: {quantum_yield: 1}\nsetpoint: {cure: 0.99}\n"), "(no error)");
}

TEST(LoadScenario, ChoiceOutsideItsListNamesTheValidValues) {
  EXPECT_EQ(LoadErrors("estimator:\n  type: kalman\n"),
            "s.yaml:2:9: estimator.type = kalman must be one of: perfect, dekf");
  EXPECT_EQ(LoadErrors("controller: {type: [mpc]}\n"),
            "s.yaml:1:20: controller.type: expected one of: open_loop, mpc, rule_based, oracle, "
            "got a sequence");
}

TEST(LoadScenario, ProfileIsANumberOrATable) {
  const Scenario constant = LoadScenarioText("target:\n  absorption: 0.8\n", "s.yaml");
  EXPECT_TRUE(constant.target.absorption.x.empty());
  EXPECT_EQ(constant.target.absorption.values, std::vector<double>{0.8});

  const Scenario table =
      LoadScenarioText("target:\n  absorption:\n    x: [0, 1.4]\n    eta: [1, 0.5]\n", "s.yaml");
  EXPECT_EQ(table.target.absorption.x, (std::vector<double>{0.0, 1.4}));
  EXPECT_EQ(table.target.absorption.values, (std::vector<double>{1.0, 0.5}));

  EXPECT_EQ(LoadErrors("target:\n  absorption: [1, 1]\n"),
            "s.yaml:2:15: target.absorption: expected a number or a table {x: [...], eta: [...]}, "
            "got a sequence");
}

TEST(LoadScenario, ProfileTableNeedsExactlyTheKeysXAndValue) {
  EXPECT_EQ(LoadErrors("target:\n  absorption:\n    x: [0, 1.4]\n"),
            "s.yaml:3:5: target.absorption: missing key 'eta'; a table needs both 'x' and 'eta'");
  EXPECT_EQ(LoadErrors("target:\n  absorption: {x: [0, 1.4], etta: [1, 1]}\n"),
            "s.yaml:2:15: target.absorption: missing key 'eta'; a table needs both 'x' and 'eta'\n"
            "s.yaml:2:29: target.absorption.etta: unknown key; did you mean 'eta'?");
}

TEST(LoadScenario, ProfileTableValuesWithinBounds) {
  EXPECT_EQ(LoadErrors("target:\n  absorption:\n    x: [0, 0.7, 1.4]\n    eta: [1, 0, 1]\n"),
            "s.yaml:4:14: target.absorption.eta[1] = 0 must be > 0");
  EXPECT_EQ(LoadErrors("target:\n  absorption:\n    x: [0, 0.7, 1.4]\n    eta: [1, x, 1]\n"),
            "s.yaml:4:14: target.absorption.eta[1]: expected a number, got 'x'");
}

TEST(LoadScenario, ProfileTableHasEqualLengthsOfAtLeastTwo) {
  EXPECT_EQ(LoadErrors("target:\n  absorption:\n    x: [0, 0.7, 1.4]\n    eta: [1, 1]\n"),
            "s.yaml:4:10: target.absorption.eta: has 2 entries but target.absorption.x has 3");
  EXPECT_EQ(LoadErrors("target:\n  absorption: {x: [0.7], eta: [1]}\n"),
            "s.yaml:2:15: target.absorption: a table needs at least 2 points, got 1");
}

TEST(LoadScenario, ProfileTableXIsStrictlyIncreasingOnThePanel) {
  EXPECT_EQ(
      LoadErrors("target:\n  absorption:\n    x: [0, 0.9, 0.7, 1.4]\n    eta: [1, 1, 1, 1]\n"),
      "s.yaml:3:17: target.absorption.x[2] = 0.7 must be > target.absorption.x[1] = 0.9 "
      "(strictly increasing)");
  EXPECT_EQ(LoadErrors("target:\n  length: 1.3\n  absorption: {x: [0, 1.4], eta: [1, 1]}\n"),
            "s.yaml:3:23: target.absorption.x[1] = 1.4 must be in [0, target.length = 1.3]");
}

TEST(LoadScenario, CrossFieldRuleIsPlacedAtTheKeyWhenGiven) {
  EXPECT_EQ(LoadErrors("time:\n  plant_dt: 0.01\n  control_dt: 0.055\n"),
            "s.yaml:3:15: time.control_dt = 0.055 must be an integer multiple of time.plant_dt = "
            "0.01");
  EXPECT_EQ(LoadErrors("actuator: {x_start: 1.3}\n"),
            "s.yaml:1:21: actuator.x_start = 1.3 must be < actuator.x_end = 1.2");
  EXPECT_EQ(LoadErrors("controller:\n  schedule:\n    t: [0, 5]\n    velocity: [0.2]\n"
                       "    power: [300, 300]\n"),
            "s.yaml:3:5: controller.schedule: t, velocity and power must have the same length, "
            "got 2, 1 and 2");
}

TEST(LoadScenario, CrossFieldRuleOnAnOmittedKeyHasNoPosition) {
  EXPECT_EQ(LoadErrors("time:\n  plant_dt: 0.03\n"),
            "s.yaml: time.control_dt = 0.05 must be an integer multiple of time.plant_dt = 0.03");
}

TEST(LoadScenario, FtcsStabilityNamesThePlantStepAndItsBound) {
  EXPECT_EQ(
      LoadErrors("time: {plant_dt: 0.01, control_dt: 0.05}\nmaterial: {conductivity: 8.0e5}\n"),
      "s.yaml:1:18: time.plant_dt = 0.01 must be <= 0.0037249068773280666 for FTCS "
      "stability: plant_dt * (2 * conductivity / dx^2 + heat_loss) / heat_capacity <= 1, "
      "dx = target.length / target.cells = 0.01");
}

TEST(LoadScenario, AllErrorsOfAFileAreReportedAtOnceInFileOrder) {
  const std::string text =
      "name: run\n"
      "time:\n"
      "  t_ned: 5\n"
      "  plant_dt: 0.01\n"
      "  control_dt: 0.055\n"
      "actuator:\n"
      "  velocity_max: -1\n"
      "estimator: {type: kalman}\n"
      "material:\n"
      "  bleaching: yes\n"
      "  bleaching: no\n";
  EXPECT_EQ(LoadErrors(text),
            "s.yaml:3:3: time.t_ned: unknown key; did you mean 't_end'?\n"
            "s.yaml:5:15: time.control_dt = 0.055 must be an integer multiple of time.plant_dt = "
            "0.01\n"
            "s.yaml:7:17: actuator.velocity_max = -1 must be > 0\n"
            "s.yaml:8:19: estimator.type = kalman must be one of: perfect, dekf\n"
            "s.yaml:10:14: material.bleaching: expected true or false, got 'yes'\n"
            "s.yaml:11:3: material.bleaching: duplicate key; first given at line 10, column 3");
  try {
    LoadScenarioText(text, "s.yaml");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    ASSERT_EQ(e.diagnostics().size(), 6u);
    const Diagnostic& d = e.diagnostics()[2];
    EXPECT_EQ(d.file, "s.yaml");
    EXPECT_EQ(d.line, 7);
    EXPECT_EQ(d.column, 17);
    EXPECT_EQ(d.key_path, "actuator.velocity_max");
    EXPECT_EQ(d.message, "= -1 must be > 0");
  }
}

TEST(LoadScenario, CrossFieldRuleIsNotRepeatedForAFieldAlreadyReported) {
  // The bad t_end keeps its default 12 s, which is below control_dt = 20 s: that is not news.
  EXPECT_EQ(LoadErrors("time: {t_end: abc, control_dt: 20}\n"),
            "s.yaml:1:15: time.t_end: expected a number, got 'abc'");
  // The bad element leaves the schedule's velocity empty; no "same length" error on top.
  EXPECT_EQ(LoadErrors("controller:\n  schedule: {t: [0, 1], velocity: [0.1, x], power: [1, 1]}\n"),
            "s.yaml:2:41: controller.schedule.velocity[1]: expected a number, got 'x'");
}

TEST(LoadScenario, YamlSyntaxErrorHasTheParserPosition) {
  EXPECT_EQ(LoadErrors("time:\n  t_end: 5\n plant_dt: 0.01\n"), "s.yaml:3:2: end of map not found");
  EXPECT_EQ(LoadErrors("time: {t_end: [1, 2}\n"), "s.yaml:1:20: illegal flow end");
  EXPECT_EQ(LoadErrors("name: a\n---\nname: b\n"),
            "s.yaml:3:1: expected a single YAML document, found 2");
}

TEST(LoadScenario, MissingFileIsAnInputError) {
  try {
    LoadScenarioFile("/nonexistent/scenario.yaml");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/scenario.yaml: cannot open file");
  }
  const std::string directory = testing::SourcePath("configs");
  try {
    LoadScenarioFile(directory);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), directory + ": is a directory, not a scenario file");
  }
}

TEST(LoadDiagnostic, FormatsPositionKeyPathAndMessage) {
  EXPECT_EQ((Diagnostic{"a.yaml", 3, 5, "time.t_end", "expected a number, got 'x'"}).Format(),
            "a.yaml:3:5: time.t_end: expected a number, got 'x'");
  EXPECT_EQ((Diagnostic{"a.yaml", 3, 5, "time.t_end", "= -1 must be > 0"}).Format(),
            "a.yaml:3:5: time.t_end = -1 must be > 0");
  EXPECT_EQ((Diagnostic{"a.yaml", 0, 0, "time.t_end", "= -1 must be > 0"}).Format(),
            "a.yaml: time.t_end = -1 must be > 0");
  EXPECT_EQ((Diagnostic{"a.yaml", 0, 0, "", "cannot open file"}).Format(),
            "a.yaml: cannot open file");
  const InputError error({{"a.yaml", 1, 1, "", "one"}, {"b.yaml", 0, 0, "k", "two"}});
  EXPECT_STREQ(error.what(), "a.yaml:1:1: one\nb.yaml: k: two");
  EXPECT_EQ(error.diagnostics().size(), 2u);
}

}  // namespace
}  // namespace curesim::config
