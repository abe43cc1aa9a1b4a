// A controller's own integral of the dose (see the header).
#include "curesim/control/dose_tracker.hpp"

#include "curesim/common/cpu_features.hpp"
#include "curesim/plant/grid.hpp"
#include "curesim/plant/physics.hpp"

namespace curesim::control {

DoseTracker::DoseTracker(const config::Scenario& s)
    : x_(plant::CellCentres(s.target.length, s.target.cells)),
      y_(plant::RowCentres(s.target)),
      distance_(s.source.distance),
      photon_energy_(plant::PhotonEnergyPerMole(s.source.wavelength)),
      control_dt_(s.time.control_dt),
      substeps_(static_cast<int>(config::PlantSubsteps(s))) {}  // <= 1e6 (ValidateScenario)

namespace {

// Add's sum over the substeps' mid points, the cells in order within each: a plain loop per mid
// point that vectorises across the cells (AVX registers in the AVX2 variant; no FMA, and the same
// divisions, so the same numbers either way).
inline __attribute__((always_inline)) void StripLoops(const Eigen::VectorXd& x, double start,
                                                      double velocity, double h, int substeps,
                                                      const plant::LambertianSource& source,
                                                      double per_irradiance,
                                                      const Eigen::VectorXd& absorption,
                                                      Eigen::VectorXd& dose) {
  const Eigen::Index n = x.size();
  const double* __restrict x_j = x.data();
  const double* __restrict eta = absorption.data();
  double* __restrict d = dose.data();
  for (int i = 0; i < substeps; ++i) {
    const double mid = start + velocity * (i + 0.5) * h;
    for (Eigen::Index j = 0; j < n; ++j) {
      const double irradiance = source.Irradiance((x_j[j] - mid) * (x_j[j] - mid));
      d[j] += eta[j] * irradiance * per_irradiance;
    }
  }
}

__attribute__((target("avx2"))) void StripAvx2(const Eigen::VectorXd& x, double start,
                                               double velocity, double h, int substeps,
                                               const plant::LambertianSource& source,
                                               double per_irradiance,
                                               const Eigen::VectorXd& absorption,
                                               Eigen::VectorXd& dose) {
  StripLoops(x, start, velocity, h, substeps, source, per_irradiance, absorption, dose);
}

void StripSse2(const Eigen::VectorXd& x, double start, double velocity, double h, int substeps,
               const plant::LambertianSource& source, double per_irradiance,
               const Eigen::VectorXd& absorption, Eigen::VectorXd& dose) {
  StripLoops(x, start, velocity, h, substeps, source, per_irradiance, absorption, dose);
}

}  // namespace

void DoseTracker::Add(Eigen::VectorXd& dose, const signals::ActuatorInput& applied,
                      double position_now, const Eigen::VectorXd& absorption) const {
  Add(common::FastestSimdPath(), dose, applied, position_now, absorption);
}

void DoseTracker::Add(common::SimdPath path, Eigen::VectorXd& dose,
                      const signals::ActuatorInput& applied, double position_now,
                      const Eigen::VectorXd& absorption) const {
  if (!(applied.power_w > 0.0)) return;
  const double h = control_dt_ / substeps_;
  const double start = position_now - applied.velocity_mps * control_dt_;
  const plant::LambertianSource source(applied.power_w, distance_);
  const double per_irradiance = h / photon_energy_;
  (path == common::SimdPath::kAvx2 ? StripAvx2 : StripSse2)(
      x_, start, applied.velocity_mps, h, substeps_, source, per_irradiance, absorption, dose);
}

void DoseTracker::AddAlong(Eigen::VectorXd& dose, const signals::ActuatorInput& applied,
                           double x_from, double y_from, double x_to, double y_to,
                           const Eigen::VectorXd& absorption) const {
  if (!(applied.power_w > 0.0)) return;
  const double h = control_dt_ / substeps_;
  const plant::LambertianSource source(applied.power_w, distance_);
  const double per_irradiance = h / photon_energy_;
  const Eigen::Index nx = x_.size();
  for (int i = 0; i < substeps_; ++i) {
    const double f = (i + 0.5) / substeps_;
    const double mid_x = x_from + f * (x_to - x_from);
    const double mid_y = y_from + f * (y_to - y_from);
    for (Eigen::Index r = 0; r < y_.size(); ++r) {
      const double across = (y_[r] - mid_y) * (y_[r] - mid_y);
      for (Eigen::Index j = 0; j < nx; ++j) {
        const Eigen::Index c = r * nx + j;
        const double irradiance = source.Irradiance((x_[j] - mid_x) * (x_[j] - mid_x) + across);
        dose[c] += absorption[c] * irradiance * per_irradiance;
      }
    }
  }
}

}  // namespace curesim::control
