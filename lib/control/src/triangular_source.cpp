#include "curesim/control/triangular_source.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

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

void BleachedSourceGainOn(const std::vector<Eigen::Index>& cells, const Eigen::VectorXd& absorption,
                          const Eigen::VectorXd& dose, double bleach_rate, Eigen::VectorXd& gain) {
  constexpr auto kPacket = static_cast<Eigen::Index>(Eigen::internal::packet_traits<double>::size);
  const Eigen::Index packets_end = dose.size() - dose.size() % kPacket;
  const auto f = static_cast<Eigen::Index>(cells.size());
  // The exponents in whole packets (the padding's exp is not used), exp taken in place.
  Eigen::ArrayXd bleaching = Eigen::ArrayXd::Zero((f + kPacket - 1) / kPacket * kPacket);
  for (Eigen::Index r = 0; r < f; ++r) bleaching(r) = -bleach_rate * dose(cells[r]);
  bleaching = bleaching.exp();
  for (Eigen::Index r = 0; r < f; ++r) {
    const Eigen::Index j = cells[r];
    if (j >= packets_end) bleaching(r) = std::exp(-bleach_rate * dose(j));
    gain(j) = std::sqrt(std::max(absorption(j), 0.0)) * bleaching(r);
  }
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
  ascending_ = std::is_sorted(cell_centres_.begin(), cell_centres_.end());
}

TriangularSource::TriangularSource(Eigen::VectorXd cell_centres_m, Eigen::VectorXd peak_factors,
                                   Eigen::VectorXd half_widths_m)
    : cell_centres_(std::move(cell_centres_m)),
      half_width_(half_widths_m.size() > 0 ? half_widths_m.maxCoeff() : 1.0),
      peak_(std::move(peak_factors)),
      widths_(std::move(half_widths_m)) {
  if (peak_.size() != cell_centres_.size() || widths_.size() != cell_centres_.size()) {
    throw std::invalid_argument("TriangularSource: " + std::to_string(cell_centres_.size()) +
                                " cells but " + std::to_string(peak_.size()) +
                                " peak factors and " + std::to_string(widths_.size()) +
                                " half widths");
  }
  if (!cell_centres_.allFinite() || !peak_.allFinite() || (peak_.array() < 0.0).any()) {
    throw std::invalid_argument(
        "TriangularSource: cell centres and peak factors must be finite, the factors >= 0");
  }
  if (!widths_.allFinite() || (widths_.array() <= 0.0).any()) {
    throw std::invalid_argument("TriangularSource: every half width must be finite and > 0");
  }
}

TriangularSource TriangularSource::AcrossThePass(Eigen::VectorXd cell_centres_m,
                                                 const Eigen::VectorXd& lateral_offsets_m,
                                                 double distance_m, double half_width_m,
                                                 double peak_cutoff) {
  const Eigen::Index n = cell_centres_m.size();
  if (lateral_offsets_m.size() != n) {
    throw std::invalid_argument("TriangularSource::AcrossThePass: " + std::to_string(n) +
                                " cells but " + std::to_string(lateral_offsets_m.size()) +
                                " lateral offsets");
  }
  if (!(distance_m > 0.0) || !(half_width_m > 0.0)) {
    throw std::invalid_argument(
        "TriangularSource::AcrossThePass: distance and half width must be > 0");
  }
  Eigen::VectorXd peak(n);
  Eigen::VectorXd widths(n);
  const double d0 = distance_m;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double dy = lateral_offsets_m(j);
    const double c = std::sqrt(dy * dy + d0 * d0);
    const double a = (d0 / c) * (d0 / c);
    peak(j) = a < peak_cutoff ? 0.0 : a;
    widths(j) = half_width_m * (c / d0);
  }
  return TriangularSource(std::move(cell_centres_m), std::move(peak), std::move(widths));
}

Eigen::VectorXd TriangularSource::Shape(double position_m) const {
  if (per_cell()) {
    return (peak_.array() *
            (1.0 - (cell_centres_.array() - position_m).abs() / widths_.array()).max(0.0))
        .matrix();
  }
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
  Eigen::MatrixXd jacobian(num_cells(), 2);
  for (Eigen::Index j = 0; j < num_cells(); ++j) jacobian.row(j) = JacobianRowOf(j, gain(j), input);
  return jacobian;
}

Eigen::RowVector2d TriangularSource::JacobianRowOf(Eigen::Index j, double gain,
                                                   const SourceInput& input) const {
  const double offset = cell_centres_(j) - input(kPosition);
  const double w = per_cell() ? widths_(j) : half_width_;
  if ((per_cell() && !(peak_(j) > 0.0)) || std::abs(offset) >= w) return Eigen::RowVector2d::Zero();
  const double sign = offset > 0.0 ? 1.0 : (offset < 0.0 ? -1.0 : 0.0);
  if (per_cell()) {
    return {gain * peak_(j) * (1.0 - std::abs(offset) / w),
            gain * peak_(j) * (input(kAmplitude) / w) * sign};
  }
  return {gain * (1.0 - std::abs(offset) / w), gain * (input(kAmplitude) / w) * sign};
}

double TriangularSource::ShapeOf(Eigen::Index j, double position_m) const {
  const double w = per_cell() ? widths_(j) : half_width_;
  const double shape = std::max(1.0 - std::abs(cell_centres_(j) - position_m) / w, 0.0);
  return per_cell() ? peak_(j) * shape : shape;
}

std::vector<Eigen::Index> TriangularSource::Footprint(double position_m) const {
  std::vector<Eigen::Index> cells;
  if (per_cell()) {
    for (Eigen::Index j = 0; j < num_cells(); ++j) {
      if (peak_(j) > 0.0 && std::abs(cell_centres_(j) - position_m) < widths_(j)) {
        cells.push_back(j);
      }
    }
    return cells;
  }
  if (!ascending_) {
    for (Eigen::Index j = 0; j < num_cells(); ++j) {
      if (std::abs(cell_centres_(j) - position_m) < half_width_) cells.push_back(j);
    }
    return cells;
  }
  // |x_j - x_a| < w is -w < x_j - x_a < w, and x_j - x_a ascends with j (rounding is monotone):
  // the cells from the first past -w, while below w.
  const double* begin = cell_centres_.data();
  const double* end = begin + num_cells();
  const double* first =
      std::partition_point(begin, end, [&](double x) { return !(x - position_m > -half_width_); });
  const double* last =
      std::partition_point(first, end, [&](double x) { return x - position_m < half_width_; });
  cells.resize(static_cast<std::size_t>(last - first));
  std::iota(cells.begin(), cells.end(), first - begin);
  return cells;
}

}  // namespace curesim::control
