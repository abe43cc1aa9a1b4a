#!/usr/bin/env bash
# Benchmarks (figures, not pass/fail). Builds Release into build/ (curesim and bench/) and prints,
# in one run, with the date, the commit and the machine:
#   - start-up: `curesim --help` and `curesim --version`, median wall time;
#   - whole runs: `curesim run` of scenarios/{uniform-low,uniform-high,uneven}.yaml, median wall
#     time (HDF5 writing included), at the scenario's own output and at each `output.level` the
#     binary knows (tried with `curesim check`; levels it does not know are left out);
#   - sweep throughput: a sweep of N seeds of uneven.yaml (output.level metrics where known) at
#     -j 1 and -j 2, wall time, the ratio t(-j1)/t(-j2) and the parallel efficiency, ratio / 2;
#     the same for a sweep of M seeds (default 1,000) at output.level metrics, for the binaries
#     that know the level;
#   - peak memory of the default uneven run (/usr/bin/time -v, maximum resident set size);
#   - N scaling: a whole uneven run at target.cells = 1400 against 140 (the DEKF's cell_size of
#     1 cm groups the 1 mm plant cells by 10);
#   - the per-step medians and p99s of bench/ (MPC step, MpcController::Compute, DEKF update), each
#     the median over a few rounds, then the whole output of the first round;
#   - the run-file write of bench/ (io::WriteRunFile of each scenario's file into tmpfs, at the
#     levels full, final and metrics with the default storage), median of W writes.
# With --baseline BIN, every figure is also taken for another curesim binary (e.g. one built from
# another commit), the binaries run alternately, and printed as a second column (--baseline may be
# repeated: one column each); the bench/ figures of a baseline come from BIN's build tree
# (BIN/../../bench) when it has them.
#
# Usage: scripts/bench.sh [--baseline BIN] [--curesim BIN] [--runs R] [--startup-runs S]
#                         [--seeds N] [--big-seeds M] [--scaling-runs K] [--bench-rounds B]
#                         [--write-repeats W]
#   --curesim BIN     measure BIN instead of building build/app/curesim
#   --runs R          whole runs per figure and binary (default 20)
#   --startup-runs S  start-up runs per figure and binary (default 50)
#   --seeds N         runs of the sweep (default 200)
#   --big-seeds M     runs of the large metrics-level sweep (default 1000; 0 leaves it out)
#   --scaling-runs K  runs per figure of the N scaling (default 10)
#   --bench-rounds B  runs of each bench/ binary (default 3)
#   --write-repeats W writes per figure of the run-file write bench (default 7)
# Wall time on a shared machine follows its load: the load average is printed at start and end,
# and only figures of one run of this script, the binaries alternating, compare well.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

runs=20 startup_runs=50 seeds=200 big_seeds=1000 scaling_runs=10 bench_rounds=3 write_repeats=7
curesim=""
baselines=()
usage() { sed -n '/^# Usage:/,/^#   --write-repeats/p' "$0" | sed 's/^# \{0,1\}//' >&2; exit 2; }
while (($#)); do
  case $1 in
    --baseline) baselines+=("${2:?}"); shift 2 ;;
    --curesim) curesim=${2:?}; shift 2 ;;
    --runs) runs=${2:?}; shift 2 ;;
    --startup-runs) startup_runs=${2:?}; shift 2 ;;
    --seeds) seeds=${2:?}; shift 2 ;;
    --big-seeds) big_seeds=${2:?}; shift 2 ;;
    --write-repeats) write_repeats=${2:?}; shift 2 ;;
    --scaling-runs) scaling_runs=${2:?}; shift 2 ;;
    --bench-rounds) bench_rounds=${2:?}; shift 2 ;;
    *) usage ;;
  esac
done

"$root/scripts/install-deps.sh" bench
if [[ -z $curesim ]]; then
  launcher=()
  if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
  cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release -DCURESIM_BUILD_TESTS=OFF \
    -DCURESIM_BUILD_BENCH=ON "${launcher[@]}" >/dev/null
  cmake --build "$root/build" -j "$(nproc)" --target curesim curesim_mpc_step_bench \
    curesim_dekf_update_bench curesim_run_file_write_bench >/dev/null
  curesim="$root/build/app/curesim"
fi
bins=("$(realpath "$curesim")")
names=("this")
for ((k = 0; k < ${#baselines[@]}; k++)); do
  bins+=("$(realpath "${baselines[k]}")")
  if ((${#baselines[@]} == 1)); then names+=("baseline"); else names+=("baseline $((k + 1))"); fi
done
nb=${#bins[@]}
for b in "${bins[@]}"; do
  [[ -x $b ]] || { echo "bench.sh: $b is not an executable" >&2; exit 2; }
done

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
uneven="$root/scenarios/uneven.yaml"

# Median of the numbers on stdin (the mean of the middle two for an even count).
median() { sort -g | awk '{ v[NR] = $1 } END { if (NR == 0) print "-";
  else if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
# One row: a label, then one column per binary.
row() { local label=$1; shift; printf '  %-44s' "$label"; printf ' %14s' "$@"; printf '\n'; }
ms() { awk -v us="$1" 'BEGIN { if (us == "-") print "-"; else printf "%.2f", us / 1000 }'; }
# Wall time in microseconds between two readings of $EPOCHREALTIME (read in this shell, not in a
# command substitution, whose fork would be timed too).
elapsed_us() { echo $((${2/./} - ${1/./})); }

# time_runs RUNS ARGS...: runs `BIN ARGS...` RUNS times for each binary that supports it
# (supported[k] is 1), alternating binaries; sets median_us[k] (microseconds) or "-".
time_runs() {
  local n=$1; shift
  local -a t=()
  local i k start end
  for ((i = 0; i < n; i++)); do
    for ((k = 0; k < nb; k++)); do
      ((supported[k])) || continue
      start=$EPOCHREALTIME
      "${bins[k]}" "$@" >/dev/null 2>"$tmp/stderr" || {
        echo "bench.sh: ${bins[k]} $* failed:" >&2; cat "$tmp/stderr" >&2; exit 1; }
      end=$EPOCHREALTIME
      t[k]+="$(elapsed_us "$start" "$end") "
    done
  done
  for ((k = 0; k < nb; k++)); do
    median_us[k]=-
    if ((supported[k])); then median_us[k]=$(printf '%s\n' ${t[k]} | median); fi
  done
}
declare -a supported=() median_us=()
all_supported() { local k; for ((k = 0; k < nb; k++)); do supported[k]=1; done; }
ms_row() {
  local label=$1 k cols=()
  for ((k = 0; k < nb; k++)); do cols+=("$(ms "${median_us[k]}")"); done
  row "$label" "${cols[@]}"
}

knows_level() { "$1" check "$uneven" --set "output.level=$2" >/dev/null 2>&1; }
levels=()
for level in full final metrics; do
  for b in "${bins[@]}"; do
    if knows_level "$b" "$level"; then levels+=("$level"); break; fi
  done
done

cpu=$(awk -F': ' '/^model name/ { print $2; exit }' /proc/cpuinfo)
commit=$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)
echo "curesim benchmarks, $(date '+%Y-%m-%d %H:%M %Z'), commit $commit"
echo "machine: $(nproc) CPUs, ${cpu:-unknown CPU}, $(uname -sr);" \
  "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
for ((k = 0; k < nb; k++)); do
  echo "  ${names[k]}: ${bins[k]}"
  libraries=$( (ldd "${bins[k]}" 2>/dev/null || true) | wc -l)
  echo "    $("${bins[k]}" --version), $libraries ldd entries (vdso and loader included)"
done
header=("${names[@]}")

echo
echo "start-up, median of $startup_runs runs (ms)"
row "" "${header[@]}"
all_supported
for arg in --help --version; do
  time_runs "$startup_runs" "$arg"
  ms_row "curesim $arg"
done

echo
echo "whole run, \`curesim run SCENARIO -o OUT -q [--set output.level=L]\`, median of $runs runs (ms)"
row "" "${header[@]}"
for scenario in uniform-low uniform-high uneven; do
  all_supported
  time_runs "$runs" run "$root/scenarios/$scenario.yaml" -o "$tmp/run.h5" -q
  ms_row "$scenario (its own output)"
  for level in "${levels[@]}"; do
    for ((k = 0; k < nb; k++)); do
      supported[k]=0
      if knows_level "${bins[k]}" "$level"; then supported[k]=1; fi
    done
    time_runs "$runs" run "$root/scenarios/$scenario.yaml" -o "$tmp/run.h5" -q --set "output.level=$level"
    ms_row "$scenario, output.level $level"
  done
done
rm -f "$tmp/run.h5"

# time_sweep BIN FILE J: `BIN sweep FILE -j J` into a fresh directory, timed in this shell; sets
# seconds.
time_sweep() {
  rm -rf "$tmp/sweep-out"
  local start=$EPOCHREALTIME
  "$1" sweep "$2" -j "$3" -o "$tmp/sweep-out" -q >/dev/null 2>"$tmp/stderr" || {
    echo "bench.sh: $1 sweep -j $3 failed:" >&2; cat "$tmp/stderr" >&2; exit 1; }
  local end=$EPOCHREALTIME
  seconds=$(awk -v us="$(elapsed_us "$start" "$end")" 'BEGIN { printf "%.2f", us / 1e6 }')
  rm -rf "$tmp/sweep-out"
}

# sweep_rows NAME: the rows -j 1 and -j 2 of the associative array NAME[k,j] (seconds, or "-" for
# a binary that did not run it), their ratio and the parallel efficiency.
sweep_rows() {
  local -n s=$1
  local j k
  for j in 1 2; do
    cols=(); for ((k = 0; k < nb; k++)); do cols+=("${s[$k,$j]}"); done
    row "-j $j" "${cols[@]}"
  done
  cols=(); eff=(); for ((k = 0; k < nb; k++)); do
    if [[ ${s[$k,1]} == - ]]; then cols+=(-); eff+=(-); continue; fi
    cols+=("$(awk -v a="${s[$k,1]}" -v b="${s[$k,2]}" 'BEGIN { printf "%.2f", a / b }')")
    eff+=("$(awk -v a="${s[$k,1]}" -v b="${s[$k,2]}" 'BEGIN { printf "%.0f %%", 50 * a / b }')")
  done
  row "ratio t(-j1)/t(-j2)" "${cols[@]}"
  row "parallel efficiency, ratio / 2" "${eff[@]}"
}

echo
echo "sweep of $seeds seeds of uneven.yaml (\`curesim sweep FILE -j J -o DIR -q\`), wall time (s)"
declare -A sweep_s
for ((k = 0; k < nb; k++)); do
  {
    echo "name: bench-sweep"
    echo "scenario: $uneven"
    echo "seeds: {first: 1, count: $seeds}"
    if knows_level "${bins[k]}" metrics; then echo "set: {output.level: metrics}"; fi
  } >"$tmp/sweep-$k.yaml"
done
for j in 1 2; do
  for ((k = 0; k < nb; k++)); do
    time_sweep "${bins[k]}" "$tmp/sweep-$k.yaml" "$j"
    sweep_s[$k,$j]=$seconds
  done
done
row "" "${header[@]}"
cols=(); for ((k = 0; k < nb; k++)); do
  if knows_level "${bins[k]}" metrics; then cols+=(metrics); else cols+=("as scenario"); fi; done
row "output" "${cols[@]}"
sweep_rows sweep_s

if ((big_seeds > 0)); then
  echo
  echo "sweep of $big_seeds seeds of uneven.yaml at output.level metrics, wall time (s)"
  declare -A big_s
  for ((k = 0; k < nb; k++)); do
    {
      echo "name: bench-sweep-metrics"
      echo "scenario: $uneven"
      echo "seeds: {first: 1, count: $big_seeds}"
      echo "set: {output.level: metrics}"
    } >"$tmp/big-$k.yaml"
  done
  for j in 1 2; do
    for ((k = 0; k < nb; k++)); do
      big_s[$k,$j]=-
      knows_level "${bins[k]}" metrics || continue
      time_sweep "${bins[k]}" "$tmp/big-$k.yaml" "$j"
      big_s[$k,$j]=$seconds
    done
  done
  row "" "${header[@]}"
  sweep_rows big_s
fi

echo
echo "peak memory of \`curesim run scenarios/uneven.yaml\` (/usr/bin/time -v, MB)"
row "" "${header[@]}"
cols=(); for ((k = 0; k < nb; k++)); do
  /usr/bin/time -v "${bins[k]}" run "$uneven" -o "$tmp/run.h5" -q 2>"$tmp/time" >/dev/null
  cols+=("$(awk -F': ' '/Maximum resident set size/ { printf "%.1f", $2 / 1024 }' "$tmp/time")")
done
row "maximum resident set size" "${cols[@]}"
rm -f "$tmp/run.h5"

echo
echo "N scaling: whole uneven run, --set target.cells=N, median of $scaling_runs runs (ms)"
row "" "${header[@]}"
all_supported
time_runs "$scaling_runs" run "$uneven" -o "$tmp/run.h5" -q
t140=("${median_us[@]}")
ms_row "N = 140"
time_runs "$scaling_runs" run "$uneven" -o "$tmp/run.h5" -q --set target.cells=1400
t1400=("${median_us[@]}")
ms_row "N = 1400 (DEKF groups 10 plant cells)"
cols=(); for ((k = 0; k < nb; k++)); do
  cols+=("$(awk -v a="${t1400[k]}" -v b="${t140[k]}" 'BEGIN { printf "%.2f", a / b }')"); done
row "t(N=1400) / t(N=140)" "${cols[@]}"
rm -f "$tmp/run.h5"

echo
echo "per-step figures of bench/, median over $bench_rounds rounds (binaries alternating)" \
  "of each run's median and of its p99 (us)"
bench_dirs=()
for ((k = 0; k < nb; k++)); do bench_dirs+=("$(dirname "$(dirname "${bins[k]}")")/bench"); done
for ((r = 0; r < bench_rounds; r++)); do
  for ((k = 0; k < nb; k++)); do
    for bench in mpc_step dekf_update; do
      exe="${bench_dirs[k]}/curesim_${bench}_bench"
      if [[ -x $exe ]]; then "$exe" >"$tmp/$bench-$k-$r.txt"; else : >"$tmp/$bench-$k-$r.txt"; fi
    done
  done
done
# bench_figure FILE SECTION LINE STAT: the figure STAT (median or p99) of the first line starting
# with LINE (after leading blanks) at or after the first line containing SECTION.
bench_figure() {
  awk -v section="$2" -v line="$3" -v stat="$4" '
    index($0, section) { on = 1 }
    on { s = $0; sub(/^ +/, "", s)
         if (index(s, line) == 1) { for (i = 1; i < NF; i++) if ($i == stat) { print $(i + 1); exit } } }
  ' "$1"
}
row "" "${header[@]}"
figures=(
  "mpc_step|defaults (active set, Cholesky scaling, polish), warm start|total|MPC numerical core, defaults, warm"
  "mpc_step|all three|Compute|MpcController::Compute, three scenarios"
  "dekf_update|DekfEstimator::Update|Update, absorption_variation_weight 50|DEKF Update, N = 140, fusion on"
  "dekf_update|DekfEstimator::Update|Update, absorption_variation_weight 0|DEKF Update, N = 140, fusion off"
  "dekf_update|Update against N|N = 1400|DEKF Update, N = 1400 filter cells"
)
# Each figure's median, then its p99 (the slow steps), for every binary.
for f in "${figures[@]}"; do
  IFS='|' read -r bench section line label <<<"$f"
  for stat in median p99; do
    cols=(); for ((k = 0; k < nb; k++)); do
      v=$(for ((r = 0; r < bench_rounds; r++)); do
            bench_figure "$tmp/$bench-$k-$r.txt" "$section" "$line" "$stat"; done | median)
      cols+=("$v"); done
    if [[ $stat == median ]]; then row "$label" "${cols[@]}"; else row "  p99" "${cols[@]}"; fi
  done
done

echo
echo "run-file write of bench/ (io::WriteRunFile into tmpfs, default storage), median of" \
  "$write_repeats writes (ms)"
for ((k = 0; k < nb; k++)); do
  for variant in default final metrics; do
    exe="${bench_dirs[k]}/curesim_run_file_write_bench"
    if [[ -x $exe ]]; then
      "$exe" "$write_repeats" --variant "$variant" >"$tmp/write-$k-$variant.txt"
    else
      : >"$tmp/write-$k-$variant.txt"
    fi
  done
done
row "" "${header[@]}"
for scenario in uniform-low uniform-high uneven; do
  for variant in default final metrics; do
    cols=(); for ((k = 0; k < nb; k++)); do
      v=$(awk -F'|' -v s="$scenario" '{ gsub(/ /, "", $2); gsub(/ /, "", $6) } $2 == s { print $6 }' \
        "$tmp/write-$k-$variant.txt")
      cols+=("${v:--}")
    done
    level=$variant; [[ $level == default ]] && level=full
    row "$scenario, level $level" "${cols[@]}"
  done
done

echo
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "bench/ output of ${names[0]}, first round:"
cat "$tmp/mpc_step-0-0.txt" "$tmp/dekf_update-0-0.txt"
