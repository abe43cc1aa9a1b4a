// Time of one DekfEstimator::Update at N = 140 on scenario 3's panel, with and without the fusion
// of eta across neighbours, and of the fusion (FuseAbsorption) alone.
//
// The camera frames come from the plant scanned open loop at 0.1 m/s and 300 W (the slowest
// operating point of docs/estimator.md, section 6: 240 frames, 0.05 s apart, camera noise 0.1 K,
// seed 1). The same frames are filtered `repeats` times per variant; the figures are per Update,
// median, 99th percentile and maximum over all of them. Last, Update at N = 140 .. 1400 (1 cm to
// 1 mm cells), per Update and per cell.
//
//   curesim_dekf_update_bench [repeats=20]

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "curesim/common/gaussian_noise.hpp"
#include "curesim/config/scenario.hpp"
#include "curesim/estimation/absorption_fusion.hpp"
#include "curesim/estimation/dekf_estimator.hpp"
#include "curesim/plant/curing_plant.hpp"
#include "curesim/plant/ir_camera.hpp"
#include "curesim/plant/physics.hpp"
#include "percentile.hpp"

namespace {

namespace config = curesim::config;
namespace estimation = curesim::estimation;
using Clock = std::chrono::steady_clock;
using curesim::bench::Percentile;

constexpr int kFrames = 240;

config::Scenario UnevenPanel(double variation_weight, int cells = config::Scenario{}.target.cells) {
  config::Scenario s;
  s.target.cells = cells;
  s.estimator.type = config::EstimatorType::kDekf;
  s.estimator.dekf.absorption_variation_weight = variation_weight;
  s.target.absorption = {{0.0, 0.33, 0.35, 0.55, 0.57, 0.78, 0.8, 1.0, 1.02, 1.4},
                         {1.0, 1.0, 0.6, 0.6, 1.0, 1.0, 1.4, 1.4, 1.0, 1.0}};
  return s;
}

std::vector<curesim::signals::Measurement> RecordFrames(const config::Scenario& s) {
  const curesim::plant::CuringPlant plant(s);
  const curesim::plant::IrCamera camera(s.sensor.noise_std);
  curesim::common::GaussianNoise noise(1);
  curesim::plant::PlantState truth = plant.Initial();
  const curesim::signals::ActuatorInput input{300.0, 0.1};
  const auto substeps = curesim::config::PlantSubsteps(s);
  std::vector<curesim::signals::Measurement> frames;
  for (int k = 0; k <= kFrames; ++k) {
    frames.push_back(
        {k * s.time.control_dt, truth.source_position_m, input, camera.Measure(truth, noise)});
    for (int sub = 0; sub < substeps; ++sub) truth = plant.Step(truth, input, s.time.plant_dt);
  }
  return frames;
}

double Microseconds(Clock::duration d) {
  return std::chrono::duration<double, std::micro>(d).count();
}

void Print(const char* name, const std::vector<double>& us) {
  std::printf("  %-36s median %7.1f us   p99 %7.1f us   max %7.1f us\n", name, Percentile(us, 0.5),
              Percentile(us, 0.99), *std::max_element(us.begin(), us.end()));
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20;
  const double default_weight = config::Scenario{}.estimator.dekf.absorption_variation_weight;
  const std::vector<curesim::signals::Measurement> frames = RecordFrames(UnevenPanel(0.0));
  std::printf("DekfEstimator::Update, N = %d, %d frames x %d repeats\n",
              config::Scenario{}.target.cells, kFrames, repeats);

  std::vector<Eigen::VectorXd> locals, local_variances;
  for (const double weight : {0.0, default_weight}) {
    const config::Scenario s = UnevenPanel(weight);
    const estimation::DekfEstimator dekf(s);
    std::vector<double> us;
    for (int r = 0; r < repeats; ++r) {
      estimation::DekfState state = dekf.Initial(frames[0]);
      for (std::size_t k = 1; k < frames.size(); ++k) {
        const auto start = Clock::now();
        state = dekf.Update(state, frames[k]);
        us.push_back(Microseconds(Clock::now() - start));
        if (r == 0 && weight == 0.0) {
          locals.push_back(state.estimate.absorption);
          local_variances.push_back(state.estimate.absorption_std.cwiseAbs2());
        }
      }
    }
    char name[64];
    std::snprintf(name, sizeof name, "Update, absorption_variation_weight %g", weight);
    Print(name, us);
  }

  // The fusion alone on each frame's unfused estimate: over the cells the source has passed, as
  // Update does, and over the whole panel (the cells ahead still at their prior).
  const Eigen::VectorXd centres =
      estimation::DekfEstimator(UnevenPanel(default_weight)).model().cell_centres();
  double checksum = 0.0;
  for (const bool whole_panel : {false, true}) {
    std::vector<double> us;
    for (int r = 0; r < repeats; ++r) {
      for (std::size_t k = 0; k < locals.size(); ++k) {
        // Passed: centre at or behind the source, as in Update.
        const Eigen::Index passed = whole_panel
                                        ? locals[k].size()
                                        : std::upper_bound(centres.begin(), centres.end(),
                                                           frames[k + 1].source_position_m) -
                                              centres.begin();
        if (passed < 2) continue;
        const auto start = Clock::now();
        const estimation::FusedAbsorption fused = estimation::FuseAbsorption(
            locals[k].head(passed), local_variances[k].head(passed), default_weight);
        us.push_back(Microseconds(Clock::now() - start));
        checksum += fused.absorption[0];
      }
    }
    char name[64];
    std::snprintf(name, sizeof name, "FuseAbsorption, %s",
                  whole_panel ? "whole panel" : "passed cells");
    Print(name, us);
  }
  std::printf("  (checksum %.9f)\n", checksum);

  // The cost against the number of filter cells (each plant cell its own, whatever its size):
  // linear if the per-cell figure holds.
  std::printf("Update against N (filter on the plant's cells, fusion on), %d frames x %d repeats\n",
              kFrames, std::max(1, repeats / 4));
  for (const int cells : {140, 280, 700, 1400}) {
    config::Scenario s = UnevenPanel(default_weight, cells);
    s.estimator.dekf.cell_size = s.target.length / cells;  // the filter on the plant's cells
    const std::vector<curesim::signals::Measurement> grid_frames = RecordFrames(s);
    const estimation::DekfEstimator dekf(s);
    std::vector<double> us;
    for (int r = 0; r < std::max(1, repeats / 4); ++r) {
      estimation::DekfState state = dekf.Initial(grid_frames[0]);
      for (std::size_t k = 1; k < grid_frames.size(); ++k) {
        const auto start = Clock::now();
        state = dekf.Update(state, grid_frames[k]);
        us.push_back(Microseconds(Clock::now() - start));
      }
    }
    const double median = Percentile(us, 0.5);
    std::printf("  N = %4d: median %8.1f us, %.3f us per cell; p99 %8.1f us\n", cells, median,
                median / cells, Percentile(us, 0.99));
  }
  return 0;
}
