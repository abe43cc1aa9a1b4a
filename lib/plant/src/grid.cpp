// Cell centres and piecewise-linear tables.
#include "curesim/plant/grid.hpp"

#include <algorithm>

namespace curesim::plant {

namespace {

// Where `at` lies in the sorted table `points`: between points lo and hi with the weight of hi;
// lo = hi with weight 0 beyond either end (the end's value held exactly).
struct Bracket {
  std::size_t lo = 0;
  std::size_t hi = 0;
  double weight = 0.0;
};
Bracket Locate(const std::vector<double>& points, double at) {
  if (at <= points.front()) return {0, 0, 0.0};
  if (at >= points.back()) return {points.size() - 1, points.size() - 1, 0.0};
  const auto hi =
      static_cast<std::size_t>(std::upper_bound(points.begin(), points.end(), at) - points.begin());
  const std::size_t lo = hi - 1;
  return {lo, hi, (at - points[lo]) / (points[hi] - points[lo])};
}

}  // namespace

double InterpolatePiecewiseLinear(const std::vector<double>& x, const std::vector<double>& values,
                                  double at) {
  const Bracket b = Locate(x, at);
  if (b.lo == b.hi) return values[b.lo];
  return values[b.lo] + b.weight * (values[b.hi] - values[b.lo]);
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

Eigen::VectorXd EvaluateAbsorption(const config::Profile& profile, const Eigen::VectorXd& x,
                                   const Eigen::VectorXd& y) {
  const Eigen::Index nx = x.size();
  const Eigen::Index ny = y.size();
  Eigen::VectorXd out(nx * ny);
  if (profile.y.empty()) {
    const Eigen::VectorXd row = EvaluateProfile(profile, x);
    for (Eigen::Index i = 0; i < ny; ++i) out.segment(i * nx, nx) = row;
    return out;
  }
  const std::size_t columns = profile.x.size();
  const auto value = [&](std::size_t row, std::size_t column) {
    return profile.values[row * columns + column];
  };
  for (Eigen::Index i = 0; i < ny; ++i) {
    const Bracket by = Locate(profile.y, y[i]);
    for (Eigen::Index j = 0; j < nx; ++j) {
      const Bracket bx = Locate(profile.x, x[j]);
      const double below =
          value(by.lo, bx.lo) + bx.weight * (value(by.lo, bx.hi) - value(by.lo, bx.lo));
      const double above =
          value(by.hi, bx.lo) + bx.weight * (value(by.hi, bx.hi) - value(by.hi, bx.lo));
      out[i * nx + j] = below + by.weight * (above - below);
    }
  }
  return out;
}

Eigen::VectorXd RowCentres(const config::TargetConfig& target) {
  if (target.cells_across == 1) return Eigen::VectorXd::Constant(1, 0.5 * target.width);
  return CellCentres(target.width, target.cells_across);
}

}  // namespace curesim::plant
