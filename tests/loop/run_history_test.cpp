// The history recorder: room for every record of a run that lasts t_end is made up front, so the
// closed loop never reallocates the history (each array is allocated once, where it stays).
#include "curesim/loop/run_history.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <vector>

#include "curesim/config/scenario.hpp"
#include "curesim/loop/closed_loop.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "curesim/plant/ir_camera.hpp"
#include "curesim/runner/run_scenario.hpp"

namespace curesim::loop {
namespace {

// Records into a HistoryRecorder, and after each record where its arrays' data are.
class AddressWatcher : public RunObserver {
 public:
  explicit AddressWatcher(HistoryRecorder& recorder) : recorder_(recorder) {}
  void OnStep(const StepRecord& record) override {
    recorder_.OnStep(record);
    const RunHistory& h = recorder_.history();
    addresses_.push_back({h.plant_cure.data(), h.sensor_temperature.data(),
                          h.estimate_absorption_std.data(), h.time.data(), h.power.data(),
                          h.solver_status.data()});
  }
  const std::vector<std::vector<const void*>>& addresses() const { return addresses_; }

 private:
  HistoryRecorder& recorder_;
  std::vector<std::vector<const void*>> addresses_;
};

// An open-loop scan too slow to reach x_end before t_end: the run lasts t_end.
config::Scenario SlowScan() {
  config::Scenario s;
  s.time.t_end = 1.0;
  s.target.cells = 40;
  s.controller.type = config::ControllerType::kOpenLoop;
  s.controller.velocity = 0.05;
  s.controller.power = 300.0;
  s.estimator.type = config::EstimatorType::kPerfect;
  return s;
}

TEST(HistoryRecorder, ReservesEveryRecordOfARunThatLastsTEndAndNeverReallocates) {
  const config::Scenario s = SlowScan();
  const plant::CuringPlant plant(s);
  const plant::IrCamera camera(s.sensor.noise_std);
  const auto estimator = runner::MakeEstimator(s, plant);
  const auto controller = runner::MakeController(s);
  const auto records = static_cast<std::size_t>(config::LastControlStep(s) + 1);
  ASSERT_EQ(records, 21u);  // t = 0, 0.05, ..., 1 s
  HistoryRecorder recorder(plant.cell_centres(), plant.absorption(), records);
  const RunHistory& h = recorder.history();
  EXPECT_EQ(h.plant_cure.capacity(), records * 40u);
  EXPECT_EQ(h.time.capacity(), records);

  AddressWatcher watcher(recorder);
  const RunOutcome outcome = RunClosedLoop(s, {plant, camera, *estimator, *controller}, watcher);
  ASSERT_EQ(outcome.reason, EndReason::kTimeLimit);
  ASSERT_EQ(h.steps(), records);
  // Full to the last element, and never moved: the data pointer of the first record is the last's.
  for (const std::vector<double>* frames :
       {&h.plant_cure, &h.plant_temperature, &h.sensor_temperature, &h.estimate_cure,
        &h.estimate_absorption, &h.estimate_cure_std, &h.estimate_absorption_std}) {
    EXPECT_EQ(frames->size(), records * 40u);
    EXPECT_EQ(frames->capacity(), frames->size());
  }
  for (const std::vector<double>* series :
       {&h.time, &h.position, &h.velocity, &h.power, &h.estimate_thermal_gain,
        &h.estimate_thermal_gain_std, &h.solve_time, &h.solver_cost}) {
    EXPECT_EQ(series->capacity(), records);
  }
  EXPECT_EQ(h.solver_status.capacity(), records);
  EXPECT_EQ(h.solver_iterations.capacity(), records);
  ASSERT_EQ(watcher.addresses().size(), records);
  for (std::size_t k = 1; k < records; ++k) {
    EXPECT_EQ(watcher.addresses()[k], watcher.addresses().front()) << "record " << k;
  }
}

TEST(HistoryRecorder, RunScenarioHoldsTheReservedHistoryOfARunThatLastsTEnd) {
  const config::Scenario s = SlowScan();
  const runner::ScenarioRun run = runner::RunScenario(s);
  ASSERT_EQ(run.outcome.reason, EndReason::kTimeLimit);
  const auto records = static_cast<std::size_t>(config::LastControlStep(s) + 1);
  EXPECT_EQ(run.history.steps(), records);
  EXPECT_EQ(run.history.plant_cure.capacity(), records * run.history.cells());
  EXPECT_EQ(run.history.sensor_temperature.capacity(), records * run.history.cells());
  EXPECT_EQ(run.history.time.capacity(), records);
}

TEST(HistoryRecorder, WithoutAReserveItStillRecordsEveryStep) {
  const config::Scenario s = SlowScan();
  const plant::CuringPlant plant(s);
  const plant::IrCamera camera(s.sensor.noise_std);
  const auto estimator = runner::MakeEstimator(s, plant);
  const auto controller = runner::MakeController(s);
  HistoryRecorder reserved(plant.cell_centres(), plant.absorption(), 21);
  HistoryRecorder growing(plant.cell_centres(), plant.absorption());
  RunClosedLoop(s, {plant, camera, *estimator, *controller}, reserved);
  RunClosedLoop(s, {plant, camera, *estimator, *controller}, growing);
  EXPECT_EQ(growing.history().plant_cure, reserved.history().plant_cure);
  EXPECT_EQ(growing.history().sensor_temperature, reserved.history().sensor_temperature);
  EXPECT_EQ(growing.history().power, reserved.history().power);
}

}  // namespace
}  // namespace curesim::loop
