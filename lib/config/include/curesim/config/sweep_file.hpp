#pragma once
// A sweep file: one base scenario and the runs made from it by `--set` overrides and seeds.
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
//   seeds: [1, 2, 3]                 # optional; replicates; or {first: 1, count: 8} (first
//                                    #   defaults to 1). Absent: one run with the base's seed.
//
// Keys of `set`, `cases` and `grid` are the dotted keys of `--set`; values are any YAML value and
// are applied exactly like `--set KEY=VALUE` (a list value of a grid key is a list of lists). A key
// may appear in only one of `set`, `cases` and `grid`; `seed` is given through `seeds`, and the
// output path through `-o DIR` (both are rejected as override keys).
//
// Runs: cases x grid x seeds. Run k is the k-th in this order: the case outermost, then the grid
// keys in the order written (the last varying fastest), the seed innermost. Overrides apply in the
// order set, case, grid, then the seed.
//
// Loading is strict like a scenario file (unknown and duplicate keys, wrong types: errors with
// FILE:LINE:COL), and every run is resolved and validated before the sweep returns: an invalid
// value anywhere fails the whole sweep, reported at its position in the sweep file (or in the base
// scenario when the problem is there), each distinct problem once.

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
  std::vector<SweepOverride> overrides;  // in application order: set, case, grid
  std::int64_t seed = 0;                 // the resolved seed (from `seeds`, else the base's)
  Scenario scenario;                     // base + overrides + seed, validated
};

struct Sweep {
  std::string file;  // the sweep file, as given
  std::string name;
  std::string scenario_path;  // the base scenario, as a path from the working directory
  // Every key some run overrides: `set`'s, then the cases' (first appearance), then the grid's.
  std::vector<std::string> override_keys;
  // Runs per point of cases x grid: the length of `seeds` (1 without). Runs index * this ..
  // (index + 1) * this - 1 differ only in their seed.
  std::size_t seeds_per_point = 1;
  std::vector<SweepRun> runs;
};

// The most runs one sweep may have.
inline constexpr std::size_t kMaxSweepRuns = 100000;

// Loads, expands and validates `path`. Throws InputError with every problem found.
Sweep LoadSweepFile(const std::string& path);

}  // namespace curesim::config
