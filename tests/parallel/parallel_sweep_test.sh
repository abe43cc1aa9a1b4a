#!/usr/bin/env bash
# The GNU parallel path of `curesim sweep`: scripts/sweep-parallel.sh on a 4-run sweep gives the
# run files and summary of a local `curesim sweep -j1` (checked with `curesim compare` and
# tests/support/compare_sweep_dirs.py), keeps a job log, and a second call (--resume) runs nothing.
# Usage: tests/parallel/parallel_sweep_test.sh CURESIM_EXECUTABLE     (ctest label `sweep`)
# Installs GNU parallel when missing (install-deps.sh parallel).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
curesim=$(realpath "${1:?usage: parallel_sweep_test.sh CURESIM_EXECUTABLE}")
started=$SECONDS
log() { echo "parallel-test [$((SECONDS - started)) s]: $*"; }
fail() {
  echo "parallel-test: $*" >&2
  exit 1
}

tmp=$(mktemp -d /tmp/curesim-parallel-test.XXXXXX)
trap 'status=$?; if ((status == 0)); then rm -rf "$tmp"; else echo "parallel-test: FAILED; files kept in $tmp"; fi' EXIT

sweep=$tmp/sweep.yaml
cat >"$sweep" <<EOF_SWEEP
name: parallel test
scenario: $root/scenarios/uniform-low.yaml
set: {time.t_end: 2}
grid:
  setpoint.cure: [0.4, 0.6]
seeds: [1, 2]
EOF_SWEEP
runs=4
"$curesim" sweep "$sweep" -j 1 -o "$tmp/local" --quiet
log "local reference: $runs runs with -j1"

# -o given; then the default directory results/<name>/ (a name with a blank, on purpose).
CURESIM=$curesim "$root/scripts/sweep-parallel.sh" "$sweep" -j 2 -o "$tmp/parallel" >"$tmp/out.txt" ||
  fail "sweep-parallel.sh exited $?: $(cat "$tmp/out.txt")"
(cd "$tmp" && CURESIM=$curesim "$root/scripts/sweep-parallel.sh" "$sweep" -j2 >/dev/null) ||
  fail "sweep-parallel.sh without -o failed"
log "sweep-parallel.sh -j 2 done (with -o, and into results/<name>/)"

jobs=$(tail -n +2 "$tmp/parallel/joblog" | wc -l)
((jobs == runs)) || fail "joblog has $jobs jobs, expected $runs"
awk -F'\t' 'NR > 1 && $7 != 0 {bad = 1} END {exit bad}' "$tmp/parallel/joblog" ||
  fail "a job failed: $(cat "$tmp/parallel/joblog")"

for ((k = 0; k < runs; ++k)); do
  name=$(printf 'run-%04d.h5' "$k")
  "$curesim" compare "$tmp/local/$name" "$tmp/parallel/$name" --rtol 0 --atol 0 >"$tmp/compare.txt" ||
    fail "curesim compare $name: $(tail -n 20 "$tmp/compare.txt")"
done
/usr/bin/python3 "$root/tests/support/compare_sweep_dirs.py" "$tmp/local" "$tmp/parallel" "$runs"
/usr/bin/python3 "$root/tests/support/compare_sweep_dirs.py" "$tmp/local" "$tmp/results/parallel test" "$runs"

# Again: parallel's --resume skips every job of the log, the files stay as they are.
before=$(stat -c %Y:%i "$tmp/parallel"/run-*.h5)
CURESIM=$curesim "$root/scripts/sweep-parallel.sh" "$sweep" -j 2 -o "$tmp/parallel" >/dev/null ||
  fail "second sweep-parallel.sh failed"
[[ $(stat -c %Y:%i "$tmp/parallel"/run-*.h5) == "$before" ]] || fail "--resume rewrote run files"
jobs=$(tail -n +2 "$tmp/parallel/joblog" | wc -l)
((jobs == runs)) || fail "the second call ran jobs again: joblog has $jobs"
log "passed"
