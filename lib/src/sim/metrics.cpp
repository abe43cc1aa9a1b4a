// Run metrics over the scan range (model.md section 5).
#include "curesim/sim/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace curesim::sim {

std::map<std::string, double> RunMetrics::Named() const {
  return {{"cure_mean", cure_mean},
          {"cure_rms_deviation", cure_rms_deviation},
          {"cure_max_deviation", cure_max_deviation},
          {"process_time", process_time_s},
          {"energy", energy_j},
          {"peak_temperature", peak_temperature_k},
          {"solve_time_median", solve_time_median_s},
          {"solve_time_max", solve_time_max_s}};
}

RunMetrics ComputeMetrics(const RunHistory& h, const config::Scenario& scenario) {
  RunMetrics m;
  const std::size_t n = h.cells();
  const std::size_t k = h.steps();
  if (k == 0) return m;
  const double setpoint = scenario.setpoint.cure;
  const double* final_cure = h.plant_cure.data() + (k - 1) * n;
  double sum = 0.0, sum_sq = 0.0, max_dev = 0.0;
  int count = 0;
  for (std::size_t j = 0; j < n; ++j) {
    if (h.x[j] < scenario.actuator.x_start || h.x[j] > scenario.actuator.x_end) continue;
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
  m.peak_temperature_k = *std::max_element(h.plant_temperature.begin(), h.plant_temperature.end());
  std::vector<double> solve = h.solve_time;
  std::sort(solve.begin(), solve.end());
  m.solve_time_median_s = solve[solve.size() / 2];
  m.solve_time_max_s = solve.back();
  return m;
}

}  // namespace curesim::sim
