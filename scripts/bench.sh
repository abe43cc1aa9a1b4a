#!/usr/bin/env bash
# Benchmarks (figures, not pass/fail): builds Release into build/ and prints
#   1. wall time of a whole `curesim run` of a 10 s open-loop scan at N = 140 (0.1 m/s over 1 m),
#      median and max over repeated runs, HDF5 writing included;
#   2. the benchmarks of bench/ when they are built (the MPC step).
# Usage: scripts/bench.sh [REPEATS]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
repeats=${1:-20}

"$root/scripts/install-deps.sh" test
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release -DCURESIM_BUILD_TESTS=OFF >/dev/null
cmake --build "$root/build" -j "$(nproc)" >/dev/null
curesim="$root/build/app/curesim"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

times=()
for ((i = 0; i < repeats; i++)); do
  start=$(date +%s%N)
  "$curesim" run "$root/scenarios/uniform-low.yaml" -o "$tmp/scan.h5" --quiet \
    --set controller.type=open_loop --set controller.velocity=0.1 --set controller.power=300 \
    --set estimator.type=perfect --set time.t_end=12
  end=$(date +%s%N)
  times+=($(( (end - start) / 1000 )))
done
steps=$(/usr/bin/python3 -c "import h5py,sys; print(h5py.File(sys.argv[1])['time'].shape[0])" "$tmp/scan.h5")
printf '%s\n' "${times[@]}" | sort -n | awk -v n="$repeats" -v steps="$steps" '
  { t[NR] = $1 }
  END { printf "open-loop scan, N=140, %d control steps (%.2f s simulated), %d runs: median %.1f ms, max %.1f ms per run\n",
        steps, (steps - 1) * 0.05, n, t[int((n + 1) / 2)] / 1000, t[n] / 1000 }'

for bench in "$root"/build/bench/*_bench; do
  [[ -x "$bench" ]] && "$bench"
done
exit 0
