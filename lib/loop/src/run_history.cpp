// The history recorder: room for the expected records up front, then each control step's record
// appended.
#include "curesim/loop/run_history.hpp"

#include <algorithm>

namespace curesim::loop {
namespace {

// Appends a record, or with `every` false replaces the one record held; with `drop_last` the
// last record held is removed first.
template <typename Vector>
void Record(std::vector<double>& out, const Vector& v, bool every, bool drop_last) {
  if (!every) {
    out.assign(v.data(), v.data() + v.size());
    return;
  }
  if (drop_last) out.resize(out.size() - static_cast<std::size_t>(v.size()));
  out.insert(out.end(), v.data(), v.data() + v.size());
}

}  // namespace

HistoryRecorder::HistoryRecorder(Eigen::VectorXd x, Eigen::VectorXd absorption, std::size_t records,
                                 FrameRecords frames, Eigen::VectorXd y) {
  RunHistory& h = history_;
  h.x = std::move(x);
  h.y = std::move(y);
  h.absorption = std::move(absorption);
  h.every_frame = !frames.last_only;
  h.frame_interval = std::max(1, frames.interval);
  const auto interval = static_cast<std::size_t>(h.frame_interval);
  const std::size_t frame_count =
      !h.every_frame ? 1 : (interval > 1 ? (records + interval - 1) / interval + 1 : records);
  const std::size_t frame_values = frame_count * h.cells();
  if (h.frames_subsampled()) h.frame_time.reserve(frame_count);
  for (std::vector<double>* frames :
       {&h.plant_cure, &h.plant_temperature, &h.sensor_temperature, &h.estimate_cure,
        &h.estimate_absorption, &h.estimate_cure_std, &h.estimate_absorption_std}) {
    frames->reserve(frame_values);
  }
  for (std::vector<double>* series :
       {&h.time, &h.position, &h.velocity, &h.power, &h.estimate_thermal_gain,
        &h.estimate_thermal_gain_std, &h.solve_time, &h.solver_cost}) {
    series->reserve(records);
  }
  if (h.panel()) {
    h.position_y.reserve(records);
    h.arc_length.reserve(records);
  }
  h.solver_status.reserve(records);
  h.solver_iterations.reserve(records);
}

void HistoryRecorder::OnStep(const StepRecord& r) {
  RunHistory& h = history_;
  h.time.push_back(r.time_s);
  h.position.push_back(r.plant.source_position_m);
  if (h.panel()) {
    h.position_y.push_back(r.plant.path.y_m);
    h.arc_length.push_back(r.plant.path.arc_m);
  }
  h.velocity.push_back(r.input.velocity_mps);
  h.power.push_back(r.input.power_w);
  const bool every = h.every_frame;
  const bool drop = last_is_provisional_;
  if (h.frames_subsampled()) {
    if (drop) h.frame_time.pop_back();
    h.frame_time.push_back(r.time_s);
    last_is_provisional_ = (h.steps() - 1) % static_cast<std::size_t>(h.frame_interval) != 0;
  }
  Record(h.plant_cure, r.cure, every, drop);
  Record(h.plant_temperature, r.plant.temperature, every, drop);
  Record(h.sensor_temperature, r.measurement.temperature, every, drop);
  Record(h.estimate_cure, Eigen::VectorXd((1.0 - r.estimate.monomer.array()).matrix()), every,
         drop);
  Record(h.estimate_absorption, r.estimate.absorption, every, drop);
  Record(h.estimate_cure_std, r.estimate.monomer_std, every, drop);
  Record(h.estimate_absorption_std, r.estimate.absorption_std, every, drop);
  for (const double t : r.plant.temperature) {
    h.peak_plant_temperature = std::max(h.peak_plant_temperature, t);
  }
  h.estimate_thermal_gain.push_back(r.estimate.thermal_gain);
  h.estimate_thermal_gain_std.push_back(r.estimate.thermal_gain_std);
  h.solve_time.push_back(r.solve_time_s);
  h.solver_status.push_back(r.report.status);
  h.solver_iterations.push_back(r.report.iterations);
  h.solver_cost.push_back(r.report.cost);
  h.energy_j = r.plant.energy_j;
}

}  // namespace curesim::loop
