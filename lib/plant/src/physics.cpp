// The physics the plant and the reduced models share (see the header).
#include "curesim/plant/physics.hpp"

#include <algorithm>

namespace curesim::plant {
namespace {

constexpr double kAvogadro = 6.02214076e23;    // 1/mol
constexpr double kPlanck = 6.62607015e-34;     // J s
constexpr double kSpeedOfLight = 299792458.0;  // m/s

}  // namespace

double PhotonEnergyPerMole(double wavelength_m) {
  return kAvogadro * kPlanck * kSpeedOfLight / wavelength_m;
}

double KineticFactor(const config::MaterialConfig& m) {
  return -m.kp_over_sqrt_kt * std::sqrt(m.quantum_yield * m.absorptivity * m.photoinitiator);
}

double BleachRate(const config::MaterialConfig& m) {
  return m.bleaching ? 0.5 * m.quantum_yield * m.absorptivity : 0.0;
}

Eigen::VectorXd LambertianIrradiance(const Eigen::VectorXd& x, double source_position,
                                     double power_w, double distance_m) {
  const LambertianSource source(power_w, distance_m);
  Eigen::VectorXd out(x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    out[j] = source.Irradiance((x[j] - source_position) * (x[j] - source_position));
  }
  return out;
}

Eigen::VectorXd LambertianIrradiance(const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                                     double source_x, double source_y, double power_w,
                                     double distance_m) {
  const LambertianSource source(power_w, distance_m);
  const Eigen::Index nx = x.size();
  Eigen::VectorXd out(nx * y.size());
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    const double across = (y[i] - source_y) * (y[i] - source_y);
    for (Eigen::Index j = 0; j < nx; ++j) {
      out[i * nx + j] = source.Irradiance((x[j] - source_x) * (x[j] - source_x) + across);
    }
  }
  return out;
}

// eta I / E_ph, operation for operation LambertianSource::PhotonFlux.
Eigen::VectorXd PhotonFlux(const Eigen::VectorXd& eta, const Eigen::VectorXd& x,
                           double source_position, double power_w, double distance_m,
                           double photon_energy) {
  return (eta.array() * LambertianIrradiance(x, source_position, power_w, distance_m).array()) /
         photon_energy;
}

Eigen::VectorXd PhotonFlux(const Eigen::VectorXd& eta, const Eigen::VectorXd& x,
                           const Eigen::VectorXd& y, double source_x, double source_y,
                           double power_w, double distance_m, double photon_energy) {
  return (eta.array() *
          LambertianIrradiance(x, y, source_x, source_y, power_w, distance_m).array()) /
         photon_energy;
}

}  // namespace curesim::plant
