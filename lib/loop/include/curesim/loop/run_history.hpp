#pragma once
// What a run records at each control step k (time t_k): the plant state at t_k, the camera frame
// taken at t_k, the estimate after that frame, the input applied over [t_k, t_k+1) and the
// controller's report. The recorder is an observer of the closed loop; the history it builds is
// what the output file and the metrics are made from.

#include <Eigen/Dense>
#include <algorithm>
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "curesim/plant/curing_plant.hpp"
#include "curesim/signals/actuator_input.hpp"
#include "curesim/signals/control_step.hpp"
#include "curesim/signals/estimate.hpp"
#include "curesim/signals/measurement.hpp"

namespace curesim::loop {

// Const views handed to observers after each control step.
struct StepRecord {
  double time_s;
  const plant::PlantState& plant;
  const Eigen::VectorXd& cure;  // 1 - M / M_init of the plant
  const signals::Measurement& measurement;
  const signals::Estimate& estimate;
  const signals::ActuatorInput& input;
  const signals::SolveReport& report;
  double solve_time_s;
};

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void OnStep(const StepRecord& record) = 0;
};

// Row-major K x N histories (time first), as written to the file; on a panel with cells across,
// each record's N = N_y N_x values row by row (plant/grid.hpp). The (time, x) arrays hold every
// record; or, with `frame_interval` k > 1, the records 0, k, 2k, ... and the last, at the times
// `frame_time`; or, when `every_frame` is false, the last record alone (N values), for an output
// level that writes no (time, x) history.
struct RunHistory {
  Eigen::VectorXd x;           // cell centres along x [m]
  Eigen::VectorXd y;           // row centres along y [m]; empty or one for a strip
  Eigen::VectorXd absorption;  // true eta [-]
  std::vector<double> time;
  std::vector<double> position, velocity, power;
  std::vector<double> position_y, arc_length;  // y_a and the path's s [m], per step (panels)
  std::vector<double> plant_cure, plant_temperature, sensor_temperature;
  std::vector<double> estimate_cure, estimate_absorption;
  std::vector<double> estimate_cure_std, estimate_absorption_std;
  std::vector<double> estimate_thermal_gain, estimate_thermal_gain_std;  // G [K], per step
  std::vector<double> solve_time;
  std::vector<int> solver_status, solver_iterations;
  std::vector<double> solver_cost;
  double energy_j = 0.0;  // at the last record
  // The largest plant temperature of every record, kept apart so that it is known when the
  // records themselves are not (-inf before the first record).
  double peak_plant_temperature = -std::numeric_limits<double>::infinity();
  bool every_frame = true;
  int frame_interval = 1;          // k: the (time, x) arrays keep every k-th record and the last
  std::vector<double> frame_time;  // the times of the records they keep, when k > 1

  std::size_t steps() const { return time.size(); }
  std::size_t rows() const { return y.size() > 1 ? static_cast<std::size_t>(y.size()) : 1; }
  std::size_t cells() const { return static_cast<std::size_t>(x.size()) * rows(); }
  // A panel with cells across: its fields are written over (y, x).
  bool panel() const { return y.size() > 1; }
  // The (time, x) arrays keep every k-th record (k > 1) and the last, on their own time axis.
  bool frames_subsampled() const { return every_frame && frame_interval > 1; }
  // The records a (time, x) array holds: steps(), every k-th and the last, or the last alone.
  std::size_t frame_records() const {
    if (!every_frame) return std::min<std::size_t>(1, steps());
    return frames_subsampled() ? frame_time.size() : steps();
  }
  // The last record of a (time, x) array (N values), or an empty span when it has not
  // frame_records() x N values.
  std::span<const double> LastFrame(const std::vector<double>& frames) const {
    const std::size_t k = frame_records(), n = cells();
    if (k == 0 || frames.size() != k * n) return {};
    return std::span(frames).last(n);
  }
};

// Which records of the (time, x) arrays a recorder keeps: every `interval`-th and the last, or
// the last alone.
struct FrameRecords {
  bool last_only = false;
  int interval = 1;
};

class HistoryRecorder : public RunObserver {
 public:
  // `records`: the records to make room for up front (config::LastControlStep + 1 for a run that
  // may last t_end), so that appending never reallocates, and a run's largest arrays are
  // allocated once; more records still fit, by reallocation.
  // With `frames.last_only` the (time, x) arrays keep the last record alone (the (time) series
  // keep every record): what the final and metrics output levels need, in N values instead of
  // K x N per array; with `frames.interval` k > 1 they keep records 0, k, 2k, ... and the last
  // (`output.frame_interval`). `y`: the rows' centres of a panel with cells across.
  HistoryRecorder(Eigen::VectorXd x, Eigen::VectorXd absorption, std::size_t records = 0,
                  FrameRecords frames = {}, Eigen::VectorXd y = {});
  void OnStep(const StepRecord& record) override;
  const RunHistory& history() const { return history_; }
  // The history, moved out: a run's largest data, never copied.
  RunHistory TakeHistory() { return std::move(history_); }

 private:
  RunHistory history_;
  // The last record kept is there only because it is the last so far (not a multiple of k): the
  // next record replaces it.
  bool last_is_provisional_ = false;
};

}  // namespace curesim::loop
