#include "curesim/control/triangular_source.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "curesim/common/text.hpp"

namespace curesim::control {

double AmplitudeFromPower(double power_w, double distance_m, double photon_energy_j_per_mol) {
  const double power = std::max(power_w, 0.0);
  return std::sqrt(power / (std::numbers::pi * distance_m * distance_m * photon_energy_j_per_mol));
}

double PowerFromAmplitude(double amplitude, double distance_m, double photon_energy_j_per_mol) {
  const double u = std::max(amplitude, 0.0);
  return std::numbers::pi * distance_m * distance_m * photon_energy_j_per_mol * u * u;
}

double AreaMatchedHalfWidth(double distance_m) { return std::numbers::pi * distance_m; }

Eigen::VectorXd SourceGain(const Eigen::VectorXd& absorption, const Eigen::VectorXd& bleaching) {
  if (absorption.size() != bleaching.size()) {
    throw std::invalid_argument("SourceGain: absorption has " + std::to_string(absorption.size()) +
                                " cells, bleaching " + std::to_string(bleaching.size()));
  }
  return absorption.cwiseMax(0.0).cwiseSqrt().cwiseProduct(bleaching);
}

TriangularSource::TriangularSource(Eigen::VectorXd cell_centres_m, double half_width_m)
    : cell_centres_(std::move(cell_centres_m)), half_width_(half_width_m) {
  if (!(half_width_ > 0.0) || !std::isfinite(half_width_)) {
    throw std::invalid_argument("TriangularSource: half width = " +
                                common::ShortestText(half_width_) + " m must be finite and > 0");
  }
  if (!cell_centres_.allFinite()) {
    throw std::invalid_argument("TriangularSource: cell centres must be finite");
  }
}

Eigen::VectorXd TriangularSource::Shape(double position_m) const {
  return (1.0 - (cell_centres_.array() - position_m).abs() / half_width_).max(0.0).matrix();
}

Eigen::VectorXd TriangularSource::Evaluate(const Eigen::VectorXd& gain,
                                           const SourceInput& input) const {
  if (gain.size() != num_cells()) {
    throw std::invalid_argument("TriangularSource::Evaluate: gain has " +
                                std::to_string(gain.size()) + " cells, the source " +
                                std::to_string(num_cells()));
  }
  return input(kAmplitude) * gain.cwiseProduct(Shape(input(kPosition)));
}

Eigen::MatrixXd TriangularSource::Jacobian(const Eigen::VectorXd& gain,
                                           const SourceInput& input) const {
  if (gain.size() != num_cells()) {
    throw std::invalid_argument("TriangularSource::Jacobian: gain has " +
                                std::to_string(gain.size()) + " cells, the source " +
                                std::to_string(num_cells()));
  }
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(num_cells(), 2);
  const double slope = input(kAmplitude) / half_width_;
  for (Eigen::Index j = 0; j < num_cells(); ++j) {
    const double offset = cell_centres_(j) - input(kPosition);
    if (std::abs(offset) >= half_width_) continue;
    const double sign = offset > 0.0 ? 1.0 : (offset < 0.0 ? -1.0 : 0.0);
    jacobian(j, kAmplitude) = gain(j) * (1.0 - std::abs(offset) / half_width_);
    jacobian(j, kPosition) = gain(j) * slope * sign;
  }
  return jacobian;
}

std::vector<Eigen::Index> TriangularSource::Footprint(double position_m) const {
  std::vector<Eigen::Index> cells;
  for (Eigen::Index j = 0; j < num_cells(); ++j) {
    if (std::abs(cell_centres_(j) - position_m) < half_width_) cells.push_back(j);
  }
  return cells;
}

}  // namespace curesim::control
