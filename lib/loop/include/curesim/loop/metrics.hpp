#pragma once
// Run metrics of model.md section 5, over the cells whose centres lie in [x_start, x_end]; on a
// panel with cells across, and between the first and the last pass's y (the scanned area).

#include <map>
#include <string>

#include "curesim/config/scenario.hpp"
#include "curesim/loop/run_history.hpp"

namespace curesim::loop {

inline constexpr double kPassedCellMargin_m = 0.05;

struct RunMetrics {
  double cure_mean = 0.0;           // final cure, mean over the scan range
  double cure_rms_deviation = 0.0;  // RMS of (cure - set point)
  double cure_max_deviation = 0.0;  // max |cure - set point|
  double process_time_s = 0.0;      // time of the last record
  double energy_j = 0.0;            // integral of phi dt
  double peak_temperature_k = 0.0;  // max of the true temperature over the run
  double solve_time_median_s = 0.0;
  double solve_time_max_s = 0.0;
  // Estimator: final cure estimate vs truth over the scan range; eta estimate vs truth over the
  // passed cells, [x_start, furthest source position] less kPassedCellMargin_m at each end.
  double estimate_cure_rms_error = 0.0;
  double estimate_absorption_rms_error = 0.0;           // absolute, eta is dimensionless
  double estimate_absorption_max_relative_error = 0.0;  // max |eta_hat / eta - 1|
  double estimate_thermal_gain_error = 0.0;  // G_hat / G - 1 at the end, signed (G of the truth)

  // name -> value, the names being the HDF5 `/metrics` attribute names.
  std::map<std::string, double> Named() const;
};

RunMetrics ComputeMetrics(const RunHistory& history, const config::Scenario& scenario);

}  // namespace curesim::loop
