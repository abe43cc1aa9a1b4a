#pragma once
// The panel's grid and the tables defined on it: cell centres, piecewise-linear profiles and
// schedules, bilinear maps. Shared by the truth plant and by the estimators' and controllers' own
// models. A field over a panel of N_y rows of N_x cells is stored row by row: cell (i, j), at
// (x_j, y_i), at index i N_x + j.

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

// eta at every cell of the panel (x_j, y_i), row by row: a constant or a table in x (the same on
// every row), or a map {x, y, values} interpolated bilinearly (constant beyond its edges).
Eigen::VectorXd EvaluateAbsorption(const config::Profile& profile, const Eigen::VectorXd& x,
                                   const Eigen::VectorXd& y);

// The centres of the panel's rows: y_i = (i + 1/2) W / N_y.
Eigen::VectorXd RowCentres(const config::TargetConfig& target);

}  // namespace curesim::plant
