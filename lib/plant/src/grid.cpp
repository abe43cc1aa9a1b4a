// Cell centres and piecewise-linear tables.
#include "curesim/plant/grid.hpp"

#include <algorithm>

namespace curesim::plant {

double InterpolatePiecewiseLinear(const std::vector<double>& x, const std::vector<double>& values,
                                  double at) {
  if (at <= x.front()) return values.front();
  if (at >= x.back()) return values.back();
  const auto hi = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), at) - x.begin());
  const std::size_t lo = hi - 1;
  const double s = (at - x[lo]) / (x[hi] - x[lo]);
  return values[lo] + s * (values[hi] - values[lo]);
}

Eigen::VectorXd EvaluateProfile(const config::Profile& profile, const Eigen::VectorXd& x) {
  Eigen::VectorXd out(x.size());
  if (profile.x.empty()) {
    out.setConstant(profile.values.at(0));
    return out;
  }
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    out[i] = InterpolatePiecewiseLinear(profile.x, profile.values, x[i]);
  }
  return out;
}

Eigen::VectorXd CellCentres(double length_m, int cells) {
  const double dx = length_m / cells;
  return (Eigen::VectorXd::LinSpaced(cells, 0.0, cells - 1.0).array() + 0.5) * dx;
}

}  // namespace curesim::plant
