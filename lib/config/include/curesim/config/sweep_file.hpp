#pragma once
// A sweep file: one base scenario and the runs made from it by `--set` overrides, parameter draws
// and seeds.
//
//   name: setpoint-velocity          # optional; default: the file name without .yaml. Names the
//                                    #   default output directory results/<name>/
//   scenario: ../uniform-low.yaml    # required; the base scenario, relative to this file
//   set:                             # optional; overrides every run gets
//     time.t_end: 8
//   cases:                           # optional; a list of override sets (each a mapping)
//     - {controller.velocity: 0.15}
//     - {controller.velocity: 0.2, controller.power: 250}
//   grid:                            # optional; a cartesian product: key -> list of values
//     setpoint.cure: [0.4, 0.5, 0.6, 0.7]
//     actuator.velocity_max: [0.15, 0.2]
//   sample:                          # optional; draws from distributions (Monte Carlo)
//     count: 500                     #   required; samples, 1..kMaxSweepRuns
//     seed: 7                        #   required, >= 0; the draws depend only on the sweep file
//     method: random                 #   optional; random (default) or latin_hypercube
//     draws:                         #   required; key -> exactly one distribution
//       material.enthalpy: {normal: {mean: 8.0e4, std: 4.0e3}}           # std > 0
//       source.distance: {uniform: [0.045, 0.055]}                        # lo < hi, in [lo, hi)
//       material.kp_over_sqrt_kt: {log_normal: {median: 0.186, sigma: 0.2}}  # sigma of ln x
//   seeds: [1, 2, 3]                 # optional; replicates; or {first: 1, count: 8} (first
//                                    #   defaults to 1). Absent: one run with the base's seed.
//
// Keys of `set`, `cases`, `grid` and `sample.draws` are the dotted keys of `--set`; values are any
// YAML value and are applied exactly like `--set KEY=VALUE` (a list value of a grid key is a list
// of lists). A key may appear in only one of `set`, `cases`, `grid` and `sample.draws`; `seed` is
// given through `seeds`, and the output path through `-o DIR` (both are rejected as override
// keys).
//
// Runs: cases x grid x samples x seeds. Run k is the k-th in this order: the case outermost, then
// the grid keys in the order written (the last varying fastest), then the sample, the seed
// innermost. Overrides apply in the order set, case, grid, the sample's draws (in the order
// written), then the seed. A draw is a number written as common::ShortestText, so its override
// text reads back as the same double (`--list` reproduces it bit for bit). Sample i's draws are
// the same in every case and grid point (common random numbers); parameter_draws.hpp says how they
// are made and what they depend on: (sample.seed, the key, i), and for latin_hypercube the count.
//
// Loading is strict like a scenario file (unknown and duplicate keys, wrong types: errors with
// FILE:LINE:COL), and every run is resolved and validated before the sweep returns: an invalid
// value anywhere fails the whole sweep, reported at its position in the sweep file (or in the base
// scenario when the problem is there), each distinct problem once. A drawn value is reported at
// its distribution, for the first run where it fails, with that run's sample and index and the
// number of runs where the draw fails:
//   s.yaml:3:57: controller.power = 311.6991670642487 must be <= source.power_max = 300
//   (drawn for sample 39, run 39; the draw fails in 39 of the 1200 runs)

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "curesim/config/scenario.hpp"

namespace curesim::config {

// One `--set`: a dotted key and its value as YAML flow text (`0.4`, `[1, 0.6, 1]`, `"a b"`).
struct SweepOverride {
  std::string key;
  std::string value;

  std::string Assignment() const { return key + "=" + value; }
};

struct SweepRun {
  std::vector<SweepOverride> overrides;  // in application order: set, case, grid, draws
  std::int64_t seed = 0;                 // the resolved seed (from `seeds`, else the base's)
  Scenario scenario;                     // base + overrides + seed, validated
};

struct Sweep {
  std::string file;  // the sweep file, as given
  std::string name;
  std::string scenario_path;  // the base scenario, as a path from the working directory
  // Every key some run overrides: `set`'s, then the cases' (first appearance), then the grid's,
  // then the draws'.
  std::vector<std::string> override_keys;
  // The keys of `sample.draws`, in the order written: they vary within a point of cases x grid.
  std::vector<std::string> drawn_keys;
  // Samples per point of cases x grid: `sample.count` (1 without).
  std::size_t samples_per_point = 1;
  // Seeds per sample: the length of `seeds` (1 without).
  std::size_t seeds_per_point = 1;
  std::vector<SweepRun> runs;

  // Runs per point of cases x grid. Runs index * this .. (index + 1) * this - 1 differ only in
  // their draws and seed (the replicates of summary-stats.csv).
  std::size_t RunsPerPoint() const { return samples_per_point * seeds_per_point; }
};

// The most runs one sweep may have.
inline constexpr std::size_t kMaxSweepRuns = 100000;

// Loads, expands and validates `path`. Throws InputError with every problem found.
Sweep LoadSweepFile(const std::string& path);

}  // namespace curesim::config
