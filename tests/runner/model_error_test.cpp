// A model error (`model:` apart from the truth) reaches the estimator and the controller only: the
// plant and the camera keep integrating the truth, so the same inputs give the same plant
// trajectory and the same frames, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "curesim/config/load.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "curesim/runner/run_scenario.hpp"
#include "support/config_helpers.hpp"

namespace curesim::runner {
namespace {

config::Scenario Uneven(const std::vector<std::string>& sets) {
  std::vector<config::Override> overrides;
  for (const std::string& s : sets) overrides.push_back({s});
  return config::LoadScenarioFile(testing::SourcePath("scenarios/uneven.yaml"), overrides);
}

const std::vector<std::string> kModelErrors = {
    "model.material.enthalpy=8.8e4", "model.material.kp_over_sqrt_kt=0.15",
    "model.source.distance=0.055", "model.material.heat_loss=5.0e5"};

TEST(ModelError, SameInputsGiveTheSamePlantAndFramesButAnotherEstimate) {
  // An open-loop scan: the inputs do not depend on the estimate.
  std::vector<std::string> open_loop = {"controller.type=open_loop", "controller.velocity=0.15",
                                        "controller.power=250", "time.t_end=8"};
  const ScenarioRun exact = RunScenario(Uneven(open_loop));
  open_loop.insert(open_loop.end(), kModelErrors.begin(), kModelErrors.end());
  const ScenarioRun wrong = RunScenario(Uneven(open_loop));
  ASSERT_EQ(wrong.history.steps(), exact.history.steps());
  EXPECT_EQ(wrong.history.power, exact.history.power);
  EXPECT_EQ(wrong.history.plant_cure, exact.history.plant_cure);
  EXPECT_EQ(wrong.history.plant_temperature, exact.history.plant_temperature);
  EXPECT_EQ(wrong.history.sensor_temperature, exact.history.sensor_temperature);
  // The estimator computed with the model: its cure estimate moved (by G's 10 %, about 0.05 at
  // the set point 0.6), and it moved nowhere else but in the estimate.
  double largest_change = 0.0;
  for (std::size_t i = 0; i < exact.history.estimate_cure.size(); ++i) {
    largest_change = std::max(
        largest_change, std::abs(wrong.history.estimate_cure[i] - exact.history.estimate_cure[i]));
  }
  EXPECT_GT(largest_change, 0.02);
}

TEST(ModelError, TheClosedLoopsPlantIsTheTruthDrivenByTheRecordedInputs) {
  // The MPC and the DEKF both compute with a wrong model; replaying the inputs they chose through
  // a plant of the truth gives back the run's plant cure, and a plant of the model would not.
  const config::Scenario s = Uneven(kModelErrors);
  const ScenarioRun run = RunScenario(s);
  const loop::RunHistory& h = run.history;
  const auto substeps = config::PlantSubsteps(s);
  const double plant_dt = s.time.control_dt / static_cast<double>(substeps);
  const plant::CuringPlant truth(s);
  const plant::CuringPlant model(config::BeliefOf(s));
  plant::PlantState state = truth.Initial();
  plant::PlantState believed = model.Initial();
  const std::size_t n = h.cells();
  double model_difference = 0.0;
  for (std::size_t k = 0; k + 1 < h.steps(); ++k) {
    const signals::ActuatorInput input{h.power[k], h.velocity[k]};
    for (std::int64_t i = 0; i < substeps; ++i) {
      state = truth.Step(state, input, plant_dt);
      believed = model.Step(believed, input, plant_dt);
    }
    const Eigen::VectorXd cure = truth.Cure(state);
    const Eigen::VectorXd believed_cure = model.Cure(believed);
    for (std::size_t j = 0; j < n; ++j) {
      ASSERT_EQ(cure[j], h.plant_cure[(k + 1) * n + j]) << "step " << k + 1 << ", cell " << j;
      model_difference = std::max(model_difference, std::abs(believed_cure[j] - cure[j]));
    }
  }
  EXPECT_GT(model_difference, 0.01);
}

}  // namespace
}  // namespace curesim::runner
