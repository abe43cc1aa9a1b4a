#pragma once
// What the controller may know of the process: an estimator's output, per plant cell.

#include <Eigen/Dense>

namespace curesim::signals {

struct Estimate {
  Eigen::VectorXd monomer;         // M / M_init per cell
  Eigen::VectorXd absorption;      // eta per cell
  Eigen::VectorXd monomer_std;     // standard deviation of monomer (0 for the perfect estimator)
  Eigen::VectorXd absorption_std;  // standard deviation of eta
  double thermal_gain = 0.0;       // G = dH M_init / rho_c [K], one number for the panel
  double thermal_gain_std = 0.0;   // 0 where G is taken as known
};

}  // namespace curesim::signals
