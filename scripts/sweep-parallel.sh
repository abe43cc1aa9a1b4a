#!/usr/bin/env bash
# Runs a sweep through GNU parallel: one job `curesim sweep SWEEP --index K` per run, N at once,
# with a job log in DIR/joblog and --resume (a second call runs only the jobs not yet in the log),
# then the collect step builds DIR/summary.csv from the run files. The files are those that
# `curesim sweep SWEEP -j N -o DIR` writes.
#
# Usage: scripts/sweep-parallel.sh SWEEP.yaml [-j N] [-o DIR]
#   -j N    jobs at once (default: the available CPUs, `nproc`)
#   -o DIR  the sweep's directory (default: results/<sweep name>, as `curesim sweep`)
# Environment: CURESIM, the curesim executable to use (default: build it into build/ like
# scripts/run.sh). Installs GNU parallel (Debian package `parallel`) when it is missing.
# Exit code: that of the collect step (0 every run finished, 1 some did not, 2 bad input).
# After editing the sweep file, remove DIR/joblog: parallel's --resume goes by job number.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

usage() {
  echo "usage: scripts/sweep-parallel.sh SWEEP.yaml [-j N] [-o DIR]" >&2
  exit 2
}

(($# >= 1)) || usage
sweep=$1
shift
jobs=$(nproc)
dir=
while (($# > 0)); do
  case $1 in
    -j) (($# >= 2)) || usage; jobs=$2; shift 2 ;;
    -j*) jobs=${1#-j}; shift ;;
    -o) (($# >= 2)) || usage; dir=$2; shift 2 ;;
    *) usage ;;
  esac
done
[[ $jobs =~ ^[1-9][0-9]*$ ]] || { echo "curesim: -j $jobs: expected a positive integer" >&2; exit 2; }

curesim=${CURESIM:-}
if [[ -z $curesim ]]; then
  "$root/scripts/install-deps.sh" build
  cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release -DCURESIM_BUILD_TESTS=OFF >/dev/null
  cmake --build "$root/build" -j "$(nproc)" --target curesim >/dev/null
  curesim=$root/build/app/curesim
fi
command -v parallel >/dev/null || "$root/scripts/install-deps.sh" parallel

# The run count and the directory, as curesim sees them (--list validates the whole sweep).
list=$("$curesim" sweep "$sweep" ${dir:+-o "$dir"} --list)
count=$(printf '%s\n' "$list" | grep -c .)
if [[ -z $dir ]]; then
  # The first run's `-o DIR/run-0000.h5`: --list quotes its arguments for the shell.
  eval "arguments=(${list%%$'\n'*})"
  for ((i = 1; i + 1 < ${#arguments[@]}; ++i)); do
    [[ ${arguments[i]} == -o ]] && dir=$(dirname "${arguments[i + 1]}")
  done
fi
mkdir -p "$dir"

status=0
seq 0 $((count - 1)) |
  parallel --will-cite --quote --jobs "$jobs" --joblog "$dir/joblog" --resume --halt never \
    "$curesim" sweep "$sweep" -o "$dir" --index {} --resume --quiet || status=$?
if ((status != 0)); then
  echo "curesim: $status of $count jobs failed (see $dir/joblog and the summary)" >&2
fi
exec "$curesim" sweep "$sweep" -o "$dir" --collect
