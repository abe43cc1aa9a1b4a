// The history recorder: appends each control step's record.
#include "curesim/loop/run_history.hpp"

namespace curesim::loop {
namespace {

void Append(std::vector<double>& out, const Eigen::VectorXd& v) {
  out.insert(out.end(), v.data(), v.data() + v.size());
}

}  // namespace

HistoryRecorder::HistoryRecorder(Eigen::VectorXd x, Eigen::VectorXd absorption) {
  history_.x = std::move(x);
  history_.absorption = std::move(absorption);
}

void HistoryRecorder::OnStep(const StepRecord& r) {
  RunHistory& h = history_;
  h.time.push_back(r.time_s);
  h.position.push_back(r.plant.source_position_m);
  h.velocity.push_back(r.input.velocity_mps);
  h.power.push_back(r.input.power_w);
  Append(h.plant_cure, r.cure);
  Append(h.plant_temperature, r.plant.temperature);
  Append(h.sensor_temperature, r.measurement.temperature);
  Append(h.estimate_cure, (1.0 - r.estimate.monomer.array()).matrix());
  Append(h.estimate_absorption, r.estimate.absorption);
  Append(h.estimate_cure_std, r.estimate.monomer_std);
  Append(h.estimate_absorption_std, r.estimate.absorption_std);
  h.estimate_thermal_gain.push_back(r.estimate.thermal_gain);
  h.estimate_thermal_gain_std.push_back(r.estimate.thermal_gain_std);
  h.solve_time.push_back(r.solve_time_s);
  h.solver_status.push_back(r.report.status);
  h.solver_iterations.push_back(r.report.iterations);
  h.solver_cost.push_back(r.report.cost);
  h.energy_j = r.plant.energy_j;
}

}  // namespace curesim::loop
