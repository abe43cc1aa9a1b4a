#!/usr/bin/env bash
# kill -9 of `curesim run` at 20 random moments (from its start to past its end), each into the
# same directory, then one more run there: no temporary is ever left after that run, and after
# every kill the target holds nothing or a whole file equal to a clean run's (compared with zero
# tolerance). Usage: kill_run_test.sh CURESIM SOURCE_DIR
set -euo pipefail
curesim=$1
source_dir=$2
dir=$(mktemp -d "${TMPDIR:-/tmp}/curesim-kill-XXXXXX")
trap 'rm -rf "$dir"' EXIT

# A run of a few tenths of a second, so that the kills land in the loop and in the writing.
cat >"$dir/s.yaml" <<'YAML'
name: killed
seed: 3
time: {t_end: 30.0}
target: {cells: 200}
controller: {type: open_loop, velocity: 0.02, power: 300}
estimator: {type: perfect}
YAML

"$curesim" run "$dir/s.yaml" -o "$dir/clean.h5" --quiet
start=$(date +%s%N)
"$curesim" run "$dir/s.yaml" -o "$dir/clean2.h5" --quiet
duration_ms=$((($(date +%s%N) - start) / 1000000))
window_ms=$((duration_ms * 12 / 10 + 1))
mkdir "$dir/out"

same_as_clean() {
  "$curesim" compare "$dir/clean.h5" "$1" --rtol 0 --atol 0 >"$dir/compare.txt" 2>&1
}

failures=0
for i in $(seq 1 20); do
  delay_ms=$((RANDOM % window_ms))
  "$curesim" run "$dir/s.yaml" -o "$dir/out/run.h5" --quiet &
  pid=$!
  sleep "$(printf '%d.%03d' $((delay_ms / 1000)) $((delay_ms % 1000)))"
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  if [[ -e "$dir/out/run.h5" ]] && ! same_as_clean "$dir/out/run.h5"; then
    echo "kill $i after ${delay_ms} ms: run.h5 differs from a clean run:"
    cat "$dir/compare.txt"
    failures=$((failures + 1))
  fi
done

"$curesim" run "$dir/s.yaml" -o "$dir/out/run.h5" --quiet
leftovers=$(find "$dir/out" -name '*.tmp-*' | wc -l)
if [[ $leftovers -ne 0 ]]; then
  echo "temporaries left after the last run:"
  ls -la "$dir/out"
  failures=$((failures + 1))
fi
if ! same_as_clean "$dir/out/run.h5"; then
  echo "the last run's file differs from a clean run:"
  cat "$dir/compare.txt"
  failures=$((failures + 1))
fi
echo "run of ${duration_ms} ms, 20 kills within ${window_ms} ms: $failures failures"
[[ $failures -eq 0 ]]
