#pragma once
// The strip's grid and the tables defined on it: cell centres, and piecewise-linear profiles and
// schedules. Shared by the truth plant and by the estimators' and controllers' own models.

#include <Eigen/Dense>
#include <vector>

#include "curesim/config/scenario.hpp"

namespace curesim::plant {

// Linear interpolation of the table (x, values) at `at`, held constant beyond its ends; `x` sorted.
double InterpolatePiecewiseLinear(const std::vector<double>& x, const std::vector<double>& values,
                                  double at);

// eta(x) of a profile at the points `x` (linear interpolation, constant beyond the table).
Eigen::VectorXd EvaluateProfile(const config::Profile& profile, const Eigen::VectorXd& x);

// Cell centres x_j = (j + 1/2) L / N.
Eigen::VectorXd CellCentres(double length_m, int cells);

}  // namespace curesim::plant
