#!/usr/bin/env bash
# Robustness of the closed loop to model error on scenarios/uniform-low.yaml, uniform-high.yaml
# and uneven.yaml: the plant's truth as shipped, the model (model.material.*, model.source.*,
# what the DEKF and the MPC believe) off. Writes docs/robustness.md and
# docs/img/robustness-monte-carlo.png; every figure there comes from this script.
#
# Usage: scripts/robustness-study.sh [BUILD_DIR] [OUT_DIR]
#   BUILD_DIR  build tree holding app/curesim (default: build-tests); not built here
#   OUT_DIR    where the run files and the sweeps' summaries go (default: results/robustness)
# Relative paths are taken from the repository root. JOBS=N sets the parallel runs (default: the
# CPUs available).
#
# It runs
#   - scenarios/sweeps/model-error-oat-<scenario>.yaml (the exact model, then each of 11 model
#     parameters at -delta and +delta) with the defaults (the thermal gain G = dH M_init / rho_c
#     known: the model's) and with G estimated (estimator.dekf.thermal_gain_initial_std=0.1,
#     absorption_common_std=0.2, through a copy of the sweep file in OUT_DIR/sweeps/);
#   - for every one-at-a-time case the open-loop baseline: the scan tuned, by the bisection of
#     scripts/compare-controllers.sh (scripts/open_loop_tuning.py), on the scenario whose truth is
#     the case's model values, then run on the true plant; cases whose model gives the same cure
#     share one tuning;
#   - scenarios/sweeps/model-error-monte-carlo-<scenario>.yaml (500 joint draws, G estimated).
# Any failed run makes it exit 1 with curesim's message; nothing is written to docs/ then.
set -euo pipefail
if (($# > 2)); then
  echo "usage: scripts/robustness-study.sh [BUILD_DIR] [OUT_DIR]" >&2
  exit 2
fi
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-build-tests}
out=${2:-results/robustness}
[[ $build == /* ]] || build=$root/$build
[[ $out == /* ]] || out=$root/$out

curesim=$build/app/curesim
if [[ ! -x $curesim ]]; then
  echo "robustness-study: no curesim executable at $curesim;" \
       "build it first (scripts/test.sh builds build-tests/, or" \
       "cmake --build BUILD_DIR --target curesim)" >&2
  exit 2
fi
python=/usr/bin/python3
[[ -x $python ]] || python=python3

jobs=${JOBS:-$(nproc)}
if [[ ! $jobs =~ ^[1-9][0-9]*$ ]]; then
  echo "robustness-study: JOBS=$jobs is not a positive integer" >&2
  exit 2
fi
mkdir -p "$out"
exec "$python" "$root/scripts/robustness_study.py" --curesim "$curesim" --root "$root" \
  --out "$out" --jobs "$jobs"
