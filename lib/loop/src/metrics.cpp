// Run metrics over the scan range (model.md section 5).
#include "curesim/loop/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <span>

#include "curesim/plant/physics.hpp"

namespace curesim::loop {

std::map<std::string, double> RunMetrics::Named() const {
  return {{"cure_mean", cure_mean},
          {"cure_rms_deviation", cure_rms_deviation},
          {"cure_max_deviation", cure_max_deviation},
          {"process_time", process_time_s},
          {"energy", energy_j},
          {"peak_temperature", peak_temperature_k},
          {"solve_time_median", solve_time_median_s},
          {"solve_time_max", solve_time_max_s},
          {"estimate_cure_rms_error", estimate_cure_rms_error},
          {"estimate_absorption_rms_error", estimate_absorption_rms_error},
          {"estimate_absorption_max_relative_error", estimate_absorption_max_relative_error},
          {"estimate_thermal_gain_error", estimate_thermal_gain_error}};
}

namespace {

// Whether cell j lies in the scanned area, `setpoint.margin` in from its edges: x in
// [x_start + margin, x_end - margin], and on a panel y between the first and the last pass's, as
// far in.
class ScannedArea {
 public:
  ScannedArea(const RunHistory& h, const config::Scenario& s)
      : history_(h),
        x_start_(s.actuator.x_start + s.setpoint.margin),
        x_end_(s.actuator.x_end - s.setpoint.margin) {
    const std::vector<double> passes = config::PassPositions(s);
    y_lo_ = *std::min_element(passes.begin(), passes.end()) + s.setpoint.margin;
    y_hi_ = *std::max_element(passes.begin(), passes.end()) - s.setpoint.margin;
  }
  double X(std::size_t j) const {
    return history_.x[static_cast<Eigen::Index>(j % static_cast<std::size_t>(history_.x.size()))];
  }
  bool Contains(std::size_t j) const {
    const double x = X(j);
    if (x < x_start_ || x > x_end_) return false;
    if (!history_.panel()) return true;
    const double y =
        history_.y[static_cast<Eigen::Index>(j / static_cast<std::size_t>(history_.x.size()))];
    return y >= y_lo_ - plant::kArrivalTolerance_m && y <= y_hi_ + plant::kArrivalTolerance_m;
  }

 private:
  const RunHistory& history_;
  double x_start_, x_end_, y_lo_ = 0.0, y_hi_ = 0.0;
};

// The estimate's final errors against the plant truth (zero for the perfect estimator).
void EstimationErrors(const RunHistory& h, const config::Scenario& scenario, RunMetrics& m) {
  const std::size_t n = h.cells();
  const std::span<const double> cure = h.LastFrame(h.plant_cure);
  const std::span<const double> cure_estimate = h.LastFrame(h.estimate_cure);
  const std::span<const double> absorption_estimate = h.LastFrame(h.estimate_absorption);
  if (cure.size() != n || cure_estimate.size() != n || absorption_estimate.size() != n) return;
  const double furthest = *std::max_element(h.position.begin(), h.position.end());
  const double lo = scenario.actuator.x_start + kPassedCellMargin_m;
  const double hi = std::min(scenario.actuator.x_end, furthest) - kPassedCellMargin_m;
  const ScannedArea area(h, scenario);
  double cure_sq = 0.0, eta_sq = 0.0, eta_rel = 0.0;
  int cure_count = 0, eta_count = 0;
  for (std::size_t j = 0; j < n; ++j) {
    if (!area.Contains(j)) continue;
    const double e = cure_estimate[j] - cure[j];
    cure_sq += e * e;
    ++cure_count;
    const double x = area.X(j);
    if (x >= lo && x <= hi) {
      const double eta = h.absorption[static_cast<Eigen::Index>(j)];
      const double eta_error = absorption_estimate[j] - eta;
      eta_sq += eta_error * eta_error;
      eta_rel = std::max(eta_rel, std::abs(eta_error) / eta);
      ++eta_count;
    }
  }
  if (!h.estimate_thermal_gain.empty()) {
    m.estimate_thermal_gain_error =
        h.estimate_thermal_gain.back() / plant::ThermalGain(scenario.material) - 1.0;
  }
  if (cure_count > 0) m.estimate_cure_rms_error = std::sqrt(cure_sq / cure_count);
  if (eta_count > 0) {
    m.estimate_absorption_rms_error = std::sqrt(eta_sq / eta_count);
    m.estimate_absorption_max_relative_error = eta_rel;
  }
}

}  // namespace

RunMetrics ComputeMetrics(const RunHistory& h, const config::Scenario& scenario) {
  RunMetrics m;
  const std::size_t n = h.cells();
  const std::size_t k = h.steps();
  if (k == 0) return m;
  const double setpoint = scenario.setpoint.cure;
  const std::span<const double> final_cure = h.LastFrame(h.plant_cure);
  if (final_cure.size() != n) return m;
  const ScannedArea area(h, scenario);
  double sum = 0.0, sum_sq = 0.0, max_dev = 0.0;
  int count = 0;
  for (std::size_t j = 0; j < n; ++j) {
    if (!area.Contains(j)) continue;
    const double dev = final_cure[j] - setpoint;
    sum += final_cure[j];
    sum_sq += dev * dev;
    max_dev = std::max(max_dev, std::abs(dev));
    ++count;
  }
  if (count > 0) {
    m.cure_mean = sum / count;
    m.cure_rms_deviation = std::sqrt(sum_sq / count);
    m.cure_max_deviation = max_dev;
  }
  m.process_time_s = h.time.back();
  m.energy_j = h.energy_j;
  // The recorder's peak, or (for a history built without one) the records' largest value.
  m.peak_temperature_k = h.peak_plant_temperature;
  for (const double t : h.plant_temperature)
    m.peak_temperature_k = std::max(m.peak_temperature_k, t);
  std::vector<double> solve = h.solve_time;
  std::sort(solve.begin(), solve.end());
  m.solve_time_median_s = solve[solve.size() / 2];
  m.solve_time_max_s = solve.back();
  EstimationErrors(h, scenario, m);
  return m;
}

}  // namespace curesim::loop
