// The history recorder: room for every record of a run that lasts t_end is made up front, so the
// closed loop never reallocates the history (each array is allocated once, where it stays).
#include "curesim/loop/run_history.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <span>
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

// The final and metrics levels keep the last record of each (time, x) array alone: N values, equal
// to the full history's last row, and the same metrics and (time) series, bit for bit.
TEST(HistoryRecorder, BelowTheFullLevelKeepsTheLastRecordAloneWithTheSameMetrics) {
  config::Scenario full = SlowScan();
  full.estimator.type = config::EstimatorType::kDekf;
  const runner::ScenarioRun every = runner::RunScenario(full);
  const std::size_t n = every.history.cells();
  const std::size_t k = every.history.steps();
  ASSERT_GT(k, 1u);
  for (const config::OutputLevel level :
       {config::OutputLevel::kFinal, config::OutputLevel::kMetrics}) {
    config::Scenario s = full;
    s.output.level = level;
    const runner::ScenarioRun last = runner::RunScenario(s);
    const RunHistory& h = last.history;
    EXPECT_FALSE(h.every_frame);
    ASSERT_EQ(h.steps(), k);
    EXPECT_EQ(h.frame_records(), 1u);
    const std::vector<double> RunHistory::*frames[] = {&RunHistory::plant_cure,
                                                       &RunHistory::plant_temperature,
                                                       &RunHistory::sensor_temperature,
                                                       &RunHistory::estimate_cure,
                                                       &RunHistory::estimate_absorption,
                                                       &RunHistory::estimate_cure_std,
                                                       &RunHistory::estimate_absorption_std};
    for (const auto member : frames) {
      const std::vector<double>& kept = h.*member;
      const std::vector<double>& all = every.history.*member;
      ASSERT_EQ(kept.size(), n);
      EXPECT_LE(kept.capacity(), n);
      EXPECT_EQ(kept, std::vector<double>(all.end() - static_cast<std::ptrdiff_t>(n), all.end()));
      const std::span<const double> final_record = h.LastFrame(kept);
      EXPECT_EQ(std::vector<double>(final_record.begin(), final_record.end()), kept);
    }
    EXPECT_EQ(h.time, every.history.time);
    EXPECT_EQ(h.power, every.history.power);
    EXPECT_EQ(h.peak_plant_temperature, every.history.peak_plant_temperature);
    const auto a = every.metrics.Named(), b = last.metrics.Named();
    for (const auto& [name, value] : a) {
      if (name.starts_with("solve_time")) continue;  // wall clock
      EXPECT_EQ(b.at(name), value) << name;
    }
  }
}

TEST(HistoryRecorder, AFrameIntervalKeepsEveryKthRecordAndTheLastWithTheSameMetrics) {
  config::Scenario full = SlowScan();
  full.estimator.type = config::EstimatorType::kDekf;
  const runner::ScenarioRun every = runner::RunScenario(full);
  const std::size_t n = every.history.cells();
  const std::size_t k = every.history.steps();  // 21: t = 0 .. 1 s
  for (const int interval : {3, 4, 20, 25}) {
    config::Scenario s = full;
    s.output.frame_interval = interval;
    const runner::ScenarioRun sub = runner::RunScenario(s);
    const RunHistory& h = sub.history;
    // The steps kept: 0, k, 2k, ... and the last, once.
    std::vector<std::size_t> kept;
    for (std::size_t i = 0; i < k; i += static_cast<std::size_t>(interval)) kept.push_back(i);
    if (kept.back() != k - 1) kept.push_back(k - 1);
    ASSERT_TRUE(h.frames_subsampled());
    ASSERT_EQ(h.frame_records(), kept.size()) << interval;
    ASSERT_EQ(h.frame_time.size(), kept.size());
    for (std::size_t r = 0; r < kept.size(); ++r) {
      EXPECT_EQ(h.frame_time[r], every.history.time[kept[r]]);
      const auto record = [&](const std::vector<double>& frames, std::size_t i) {
        return std::vector<double>(frames.begin() + static_cast<std::ptrdiff_t>(i * n),
                                   frames.begin() + static_cast<std::ptrdiff_t>((i + 1) * n));
      };
      EXPECT_EQ(record(h.plant_cure, r), record(every.history.plant_cure, kept[r]));
      EXPECT_EQ(record(h.estimate_absorption_std, r),
                record(every.history.estimate_absorption_std, kept[r]));
    }
    EXPECT_EQ(h.plant_cure.size(), kept.size() * n);
    EXPECT_EQ(h.time, every.history.time);
    const auto a = every.metrics.Named(), b = sub.metrics.Named();
    for (const auto& [name, value] : a) {
      if (name.starts_with("solve_time")) continue;  // wall clock
      EXPECT_EQ(b.at(name), value) << name;
    }
  }
}

}  // namespace
}  // namespace curesim::loop
