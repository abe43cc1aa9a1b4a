#!/usr/bin/env bash
# Submits a curesim sweep to Slurm: a job array with one task per run (scripts/slurm/sweep.sbatch,
# --array=0-(N-1) from `curesim sweep --list`), and a collect job that starts when the whole array
# has ended (--dependency=afterany, so that failed or cancelled runs are recorded in the summary
# too) and writes DIR/summary.csv. Prints "ARRAY_JOB_ID COLLECT_JOB_ID" on stdout.
#
# Usage: scripts/slurm/submit.sh SWEEP.yaml [-o DIR] [--max-running K] [-- SBATCH_OPTION...]
#   -o DIR            the sweep's directory (default: results/<sweep name>, as `curesim sweep`);
#                     job logs go to DIR/logs/
#   --max-running K   at most K array tasks at once (--array=0-(N-1)%K)
#   -- ...            passed to both sbatch calls (--partition, --time, --account, ...)
# Environment: CURESIM, the curesim executable (default: build/app/curesim, built like
# scripts/run.sh); it must be reachable from the compute nodes. Paths are taken relative to the
# current directory, which the jobs run in. A cluster's MaxArraySize (default 1001) bounds N.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)

usage() {
  echo "usage: scripts/slurm/submit.sh SWEEP.yaml [-o DIR] [--max-running K] [-- SBATCH_OPTION...]" >&2
  exit 2
}

(($# >= 1)) || usage
sweep=$1
shift
dir=
throttle=
sbatch_options=()
while (($# > 0)); do
  case $1 in
    -o) (($# >= 2)) || usage; dir=$2; shift 2 ;;
    --max-running) (($# >= 2)) || usage; throttle=%$2; shift 2 ;;
    --) shift; sbatch_options=("$@"); break ;;
    *) usage ;;
  esac
done

curesim=${CURESIM:-}
if [[ -z $curesim ]]; then
  "$root/scripts/install-deps.sh" build
  cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release -DCURESIM_BUILD_TESTS=OFF >/dev/null
  cmake --build "$root/build" -j "$(nproc)" --target curesim >/dev/null
  curesim=$root/build/app/curesim
fi
curesim=$(realpath "$curesim")

# The run count and the directory, as curesim sees them (--list validates the whole sweep first).
list=$("$curesim" sweep "$sweep" ${dir:+-o "$dir"} --list)
count=$(printf '%s\n' "$list" | grep -c .)
if [[ -z $dir ]]; then
  # The first run's `-o DIR/run-0000.h5`: --list quotes its arguments for the shell.
  eval "arguments=(${list%%$'\n'*})"
  for ((i = 1; i + 1 < ${#arguments[@]}; ++i)); do
    [[ ${arguments[i]} == -o ]] && dir=$(dirname "${arguments[i + 1]}")
  done
fi
mkdir -p "$dir/logs"

export CURESIM=$curesim
array=$(sbatch --parsable --array="0-$((count - 1))$throttle" --output="$dir/logs/run-%a.out" \
  "${sbatch_options[@]}" "$root/scripts/slurm/sweep.sbatch" "$sweep" "$dir")
array=${array%%;*}  # `id;cluster` on a multi-cluster set-up
collect=$(sbatch --parsable --dependency="afterany:$array" --job-name=curesim-collect \
  --output="$dir/logs/collect.out" "${sbatch_options[@]}" \
  "$root/scripts/slurm/sweep.sbatch" --collect "$sweep" "$dir")
collect=${collect%%;*}
echo "curesim: submitted $count runs as job array $array, collect job $collect; files in $dir" >&2
echo "$array $collect"
