// The `model:` section: what the estimator and the controller believe, apart from the truth
// (`material`, `source`). Omitted keys follow the truth, given keys are checked like the truth's,
// and the resolved scenario records both.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "curesim/config/load.hpp"
#include "support/config_helpers.hpp"

namespace curesim::config {
namespace {

using testing::FlatScenario;
using testing::Flatten;
using testing::OverrideErrors;

Scenario Load(const std::string& text, const std::vector<std::string>& assignments = {}) {
  std::vector<Override> overrides;
  for (const std::string& a : assignments) overrides.push_back({a});
  return LoadScenarioText(text, "s.yaml", overrides);
}

// The fields under `prefix` (`material.`), with the prefix cut off.
FlatScenario FieldsUnder(const Scenario& s, const std::string& prefix) {
  FlatScenario out;
  for (const auto& [key, value] : Flatten(s)) {
    if (key.rfind(prefix, 0) == 0) out.emplace_back(key.substr(prefix.size()), value);
  }
  return out;
}

TEST(ModelSection, OmittedEqualsTheTruthEvenWhenTheTruthChanges) {
  const Scenario s =
      Load("material: {enthalpy: 9.0e4}\nsource: {distance: 0.06}\n", {"material.heat_loss=3.0e5"});
  EXPECT_EQ(s.model.material.enthalpy, 9.0e4);
  EXPECT_EQ(s.model.material.heat_loss, 3.0e5);
  EXPECT_EQ(s.model.source.distance, 0.06);
  EXPECT_EQ(FieldsUnder(s, "model.material."), FieldsUnder(s, "material."));
  EXPECT_EQ(FieldsUnder(s, "model.source."), FieldsUnder(s, "source."));
  EXPECT_TRUE(ModelErrors(s).empty());
}

TEST(ModelSection, AGivenKeyChangesTheModelAloneAndIsListed) {
  const Scenario s = Load("model:\n  material: {enthalpy: 8.4e4}\n",
                          {"model.source.distance=0.055", "model.material.bleaching=false"});
  EXPECT_EQ(s.material.enthalpy, 8.0e4);  // the truth keeps its default
  EXPECT_EQ(s.source.distance, 0.05);
  EXPECT_EQ(s.model.material.enthalpy, 8.4e4);
  EXPECT_EQ(s.model.source.distance, 0.055);
  EXPECT_EQ(s.model.material.heat_capacity, s.material.heat_capacity);
  const std::vector<ModelError> errors = ModelErrors(s);
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_EQ(errors[0].key, "model.material.enthalpy");
  EXPECT_EQ(errors[0].model, "84000");
  EXPECT_EQ(errors[0].truth, "80000");
  EXPECT_EQ(errors[1].key, "model.material.bleaching");
  EXPECT_EQ(errors[1].model, "false");
  EXPECT_EQ(errors[2].key, "model.source.distance");
}

TEST(ModelSection, BeliefOfSwapsMaterialAndSourceOnly) {
  const Scenario s = Load("", {"model.material.kp_over_sqrt_kt=0.15", "model.source.distance=0.045",
                               "setpoint.cure=0.7"});
  const Scenario belief = BeliefOf(s);
  EXPECT_EQ(belief.material.kp_over_sqrt_kt, 0.15);
  EXPECT_EQ(belief.source.distance, 0.045);
  EXPECT_EQ(belief.setpoint.cure, 0.7);
  EXPECT_EQ(FieldsUnder(belief, "target."), FieldsUnder(s, "target."));
  EXPECT_EQ(FieldsUnder(belief, "actuator."), FieldsUnder(s, "actuator."));
  Scenario exact = s;
  ModelFromTruth(exact);
  EXPECT_TRUE(ModelErrors(exact).empty());
  EXPECT_EQ(Flatten(BeliefOf(exact)), Flatten(exact));
}

TEST(ModelSection, RoundTripKeepsBothAndTheModelIsWrittenInFull) {
  const Scenario s = Load("", {"model.material.enthalpy=8.8e4", "material.conductivity=600"});
  const std::string yaml = ScenarioToYaml(s);
  EXPECT_NE(yaml.find("model:\n  material:\n    kp_over_sqrt_kt: 0.186\n"), std::string::npos)
      << yaml;
  const Scenario again = LoadScenarioText(yaml, "again.yaml");
  EXPECT_EQ(Flatten(again), Flatten(s));
  EXPECT_EQ(again.model.material.conductivity, 600.0);  // written out: no longer follows
}

TEST(ModelSection, ValuesAreCheckedLikeTheTruths) {
  EXPECT_EQ(OverrideErrors("model.material.enthalpyy=1"),
            "--set model.material.enthalpyy=1:1:16: model.material.enthalpyy: unknown key; did "
            "you mean 'enthalpy'?");
  EXPECT_EQ(OverrideErrors("model.source.distance=0"),
            "--set model.source.distance=0:1:23: model.source.distance = 0 must be in [0.001, 10]");
  EXPECT_EQ(OverrideErrors("model.actuator.x_end=1"),
            "--set model.actuator.x_end=1:1:7: model.actuator: unknown key; expected one of: "
            "material, source");
}

TEST(ModelSection, TheModelsConductionMustBeStableAtThePlantStep) {
  // 1e6 W/(m K) at 1 cm cells: plant_dt (2 lambda / dx^2 + h) / rho_c = 3.36 > 1.
  const std::string errors = OverrideErrors("model.material.conductivity=1e6");
  EXPECT_NE(errors.find("model.material.conductivity = 1e+06 must be <= 297980 for FTCS "
                        "stability"),
            std::string::npos)
      << errors;
  EXPECT_EQ(errors.find("time.plant_dt"), errors.find("time.plant_dt = 0.01)")) << errors;
}

}  // namespace
}  // namespace curesim::config
