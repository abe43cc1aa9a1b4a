#!/usr/bin/env bash
# Baseline comparison on scenarios/uniform-low.yaml, uniform-high.yaml and uneven.yaml: the oracle
# (the schedule optimised on the truth, docs/oracle.md; also at the MPC's process time), the closed
# loop (MPC on the DEKF estimate, the shipped scenarios as they are; and on the plant truth), the
# rule-based controller and the open-loop scan tuned for nominal absorption. Prints a markdown
# table of the controllers' final-cure uniformity, process time and energy and the MPC's ratio to
# the oracle (the tables of docs/results.md), and plots the oracle's and the MPC's power and
# velocity (OUT_DIR/NAME-oracle-mpc.png; with PLOTS=DIR also DIR/NAME.png, docs/img/oracle for
# the docs).
#
# Usage: scripts/compare-controllers.sh [BUILD_DIR] [OUT_DIR]
#   BUILD_DIR  build tree holding app/curesim (default: build-tests); not built here
#   OUT_DIR    where the run files and table.md go (default: results/compare-controllers)
# Relative paths are taken from the repository root. JOBS=N sets the parallel runs (default:
# up to 3, the CPUs available).
#
# Open-loop tuning: full speed (actuator.velocity_max), and the power whose scan of a nominal
# panel (target.absorption=1.0, estimator.type=perfect) ends with /metrics@cure_mean at the set
# point, by 30 bisection steps on [0, power_max], as NominalOpenLoopPower() in
# tests/runner/closed_loop_dekf_test.cpp. Where power_max at full speed cannot reach the set point
# (uniform-high, 0.8), the power is power_max and the velocity is bisected instead. The tuned scan
# then runs on the scenario's real panel with its estimator as shipped.
set -euo pipefail
if (($# > 2)); then
  echo "usage: scripts/compare-controllers.sh [BUILD_DIR] [OUT_DIR]" >&2
  exit 2
fi
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-build-tests}
out=${2:-results/compare-controllers}
[[ $build == /* ]] || build=$root/$build
[[ $out == /* ]] || out=$root/$out

curesim=$build/app/curesim
if [[ ! -x $curesim ]]; then
  echo "compare-controllers: no curesim executable at $curesim;" \
       "build it first (scripts/test.sh builds build-tests/, or" \
       "cmake --build BUILD_DIR --target curesim)" >&2
  exit 2
fi
python=/usr/bin/python3
[[ -x $python ]] || python=python3

jobs=${JOBS:-$(nproc)}
if [[ ! $jobs =~ ^[1-9][0-9]*$ ]]; then
  echo "compare-controllers: JOBS=$jobs is not a positive integer" >&2
  exit 2
fi
((jobs <= 3)) || jobs=3
mkdir -p "$out"
plots=${PLOTS:-}
[[ -z $plots || $plots == /* ]] || plots=$root/$plots
exec "$python" "$root/scripts/compare_controllers.py" --curesim "$curesim" --root "$root" \
  --out "$out" --jobs "$jobs" --plots "$plots"
