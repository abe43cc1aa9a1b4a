#!/usr/bin/env bash
# One run of a curesim sweep per task of a Slurm job array; with --collect, the collect step that
# builds DIR/summary.csv from the run files. Submitted by scripts/slurm/submit.sh, which counts
# the runs with `curesim sweep --list` and sets the array on the command line:
#   sbatch --array=0-(N-1) scripts/slurm/sweep.sbatch SWEEP.yaml DIR
#   sbatch --dependency=afterany:ARRAY_JOB scripts/slurm/sweep.sbatch --collect SWEEP.yaml DIR
# Task K runs `curesim sweep SWEEP -o DIR --index K --resume`: the file the in-process pool would
# write, and nothing when it is already there. Cancelling or a time limit sends SIGTERM: the run
# stops at its next control step, writes no partial file and records `stopped` in DIR/<run>.status.
# The executable is $CURESIM (submit.sh exports it), else `curesim` on PATH. Paths are relative to
# the directory the job was submitted from (Slurm's default working directory).
#SBATCH --job-name=curesim-sweep
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail

curesim=${CURESIM:-curesim}
if [[ ${1:-} == --collect ]]; then
  (($# == 3)) || { echo "usage: sweep.sbatch --collect SWEEP.yaml DIR" >&2; exit 2; }
  exec "$curesim" sweep "$2" -o "$3" --collect
fi
(($# == 2)) || { echo "usage: sweep.sbatch SWEEP.yaml DIR (as a job array)" >&2; exit 2; }
if [[ -z ${SLURM_ARRAY_TASK_ID:-} ]]; then
  echo "sweep.sbatch: not a task of a job array: submit with scripts/slurm/submit.sh" >&2
  exit 2
fi
exec "$curesim" sweep "$1" -o "$2" --index "$SLURM_ARRAY_TASK_ID" --resume
