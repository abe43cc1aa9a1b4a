#!/usr/bin/env bash
# The Slurm path of `curesim sweep`, for real: starts munged, slurmctld and slurmd on localhost
# with a single-node configuration written into a temporary directory, submits a 4-run sweep with
# scripts/slurm/submit.sh (a job array and its collect job), waits for both, and checks every run
# file and the summary against a local `curesim sweep -j1` of the same sweep (with
# `curesim compare` and tests/support/compare_sweep_dirs.py). Stops the daemons it started, by
# PID, on any exit. Every wait is bounded.
#
# Usage: tests/slurm/slurm_sweep_test.sh CURESIM_EXECUTABLE     (ctest label `slurm`)
# Needs root (slurmd runs the jobs as SlurmUser=root); exits 77 (ctest: skipped) otherwise.
# Installs Debian's slurmctld, slurmd, slurm-client and munge when missing (install-deps.sh test).
# Set KEEP_SLURM_TEST_DIR=1 to keep the temporary directory (kept anyway on failure).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
curesim=$(realpath "${1:?usage: slurm_sweep_test.sh CURESIM_EXECUTABLE}")
started=$SECONDS
log() { echo "slurm-test [$((SECONDS - started)) s]: $*"; }

if [[ $(id -u) -ne 0 ]]; then
  echo "slurm-test: skipped: needs root to run slurmd (SlurmUser=root)"
  exit 77
fi
for tool in munged mungekey munge slurmctld slurmd sbatch squeue sinfo scontrol; do
  if ! command -v "$tool" >/dev/null; then
    log "installing Slurm and munge ($tool is missing)"
    "$root/scripts/install-deps.sh" test
    break
  fi
done

# Nothing of a surrounding Slurm job (a developer inside an allocation) may leak into ours.
while read -r name; do unset "$name"; done < <(compgen -e | grep '^SLURM_' || true)

tmp=$(mktemp -d /tmp/curesim-slurm-test.XXXXXX)
chmod 755 "$tmp"
mkdir -p "$tmp/munge-key" "$tmp/munge-run" "$tmp/state" "$tmp/spool" "$tmp/log"
chmod 700 "$tmp/munge-key"
chmod 755 "$tmp/munge-run"  # munged wants its socket directory reachable by everyone

daemons=()  # "name:pid", in start order
dump_logs() {
  for f in "$tmp"/log/*; do
    [[ -f $f ]] || continue
    echo "----- $f (last 40 lines)"
    tail -n 40 "$f"
  done
  for f in "$tmp"/slurm/logs/*; do
    [[ -f $f ]] || continue
    echo "----- $f"
    cat "$f"
  done
}
stop_daemons() {
  local entry pid i
  for ((i = ${#daemons[@]} - 1; i >= 0; --i)); do
    entry=${daemons[i]}
    pid=${entry#*:}
    kill -TERM "$pid" 2>/dev/null || true
  done
  for entry in "${daemons[@]}"; do
    pid=${entry#*:}
    for ((i = 0; i < 100 && $(kill -0 "$pid" 2>/dev/null && echo 1 || echo 0); ++i)); do
      sleep 0.1
    done
    if kill -0 "$pid" 2>/dev/null; then
      log "${entry%%:*} (pid $pid) did not stop on SIGTERM in 10 s: SIGKILL"
      kill -KILL "$pid" 2>/dev/null || true
    fi
    wait "$pid" 2>/dev/null || true
  done
  daemons=()
}
on_exit() {
  local status=$?
  stop_daemons
  if ((status != 0)); then
    dump_logs
    echo "slurm-test: FAILED (exit $status); files kept in $tmp"
  elif [[ -n ${KEEP_SLURM_TEST_DIR:-} ]]; then
    echo "slurm-test: files kept in $tmp"
  else
    rm -rf "$tmp"
  fi
}
trap on_exit EXIT
fail() {
  echo "slurm-test: $*" >&2
  exit 1
}
alive() {
  local entry
  for entry in "${daemons[@]}"; do
    kill -0 "${entry#*:}" 2>/dev/null || fail "${entry%%:*} (pid ${entry#*:}) exited"
  done
}

# --- the sweep, and the reference run on this machine -------------------------------------------
sweep=$tmp/sweep.yaml
cat >"$sweep" <<EOF
name: slurm-test
scenario: $root/scenarios/uniform-low.yaml
set: {time.t_end: 2}
grid:
  setpoint.cure: [0.4, 0.6]
seeds: [1, 2]
EOF
runs=4
"$curesim" sweep "$sweep" -j 1 -o "$tmp/local" --quiet
log "local reference: $runs runs with -j1 in $tmp/local"

# --- munge ----------------------------------------------------------------------------------
mungekey --create --keyfile="$tmp/munge-key/munge.key"
chmod 600 "$tmp/munge-key/munge.key"
socket=$tmp/munge-run/munge.socket
munged --foreground --socket="$socket" --key-file="$tmp/munge-key/munge.key" \
  --pid-file="$tmp/munge-run/munged.pid" --seed-file="$tmp/munge-key/munged.seed" \
  --log-file="$tmp/log/munged.log" >"$tmp/log/munged.out" 2>&1 &
daemons+=("munged:$!")
for ((i = 0; ; ++i)); do
  alive
  if munge --socket="$socket" --no-input 2>/dev/null | unmunge --socket="$socket" >/dev/null 2>&1; then
    break
  fi
  ((i < 100)) || fail "munged did not answer within 10 s"
  sleep 0.1
done
log "munged up (socket $socket)"

# --- slurmctld and slurmd ----------------------------------------------------------------------
read -r ctld_port slurmd_port < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
cpus=$(nproc)
memory_mb=$(awk '/^MemAvailable:/ {print int($2 / 1024 / 2)}' /proc/meminfo)
((memory_mb >= 256)) || memory_mb=256
export SLURM_CONF=$tmp/slurm.conf
cat >"$SLURM_CONF" <<EOF
# Single-node cluster of slurm_sweep_test.sh: everything in $tmp, no accounting.
ClusterName=curesimtest
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
MailProg=/bin/true
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MinJobAge=600
NodeName=localhost CPUs=$cpus RealMemory=$memory_mb State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -f "$SLURM_CONF" >"$tmp/log/slurmctld.out" 2>&1 &
daemons+=("slurmctld:$!")
slurmd -D -N localhost -f "$SLURM_CONF" >"$tmp/log/slurmd.out" 2>&1 &
daemons+=("slurmd:$!")
for ((i = 0; ; ++i)); do
  alive
  state=$(sinfo --noheader --nodes=localhost --format=%T 2>/dev/null || true)
  [[ $state == idle ]] && break
  ((i < 120)) || fail "node localhost not idle within 60 s (state: '${state:-no answer}')"
  sleep 0.5
done
log "slurmctld (port $ctld_port) and slurmd (port $slurmd_port) up, node localhost idle," \
  "$cpus CPUs, ${memory_mb} MB"

# --- submit the sweep and wait -------------------------------------------------------------------
submitted=$SECONDS
read -r array collect < <(cd "$tmp" && CURESIM=$curesim "$root/scripts/slurm/submit.sh" "$sweep" -o "$tmp/slurm")
[[ -n $array && -n $collect ]] || fail "submit.sh printed no job ids"
log "submitted job array $array (tasks 0-$((runs - 1))) and collect job $collect"
for ((i = 0; ; ++i)); do
  alive
  pending=$(squeue --noheader --jobs="$array,$collect" --format=%i 2>/dev/null | wc -l)
  ((pending == 0)) && break
  ((i < 360)) || fail "jobs not finished within 180 s: $(squeue --jobs="$array,$collect" 2>&1)"
  sleep 0.5
done
log "jobs ended $((SECONDS - submitted)) s after submission"
scontrol --oneliner show job "$array" >"$tmp/array-jobs.txt"
scontrol --oneliner show job "$collect" >"$tmp/collect-job.txt"
tasks=$(grep -c 'JobState=COMPLETED' "$tmp/array-jobs.txt" || true)
((tasks == runs)) || fail "$tasks of $runs array tasks COMPLETED: $(grep -o 'JobState=[A-Z]*' "$tmp/array-jobs.txt" | tr '\n' ' ')"
grep -q 'JobState=COMPLETED' "$tmp/collect-job.txt" ||
  fail "collect job: $(grep -o 'JobState=[A-Z_]* Reason=[^ ]*' "$tmp/collect-job.txt")"
[[ -f $tmp/slurm/logs/run-0.out && -f $tmp/slurm/logs/collect.out ]] || fail "no job logs in $tmp/slurm/logs"

# --- the Slurm results against the local ones ----------------------------------------------------
if "$curesim" compare --help >/dev/null 2>&1; then
  for ((k = 0; k < runs; ++k)); do
    name=$(printf 'run-%04d.h5' "$k")
    "$curesim" compare "$tmp/local/$name" "$tmp/slurm/$name" --rtol 0 --atol 0 >"$tmp/compare-$k.txt" ||
      fail "curesim compare $name: $(tail -n 20 "$tmp/compare-$k.txt")"
  done
  log "curesim compare --rtol 0 --atol 0: all $runs run files identical"
fi
/usr/bin/python3 "$root/tests/support/compare_sweep_dirs.py" "$tmp/local" "$tmp/slurm" "$runs"

# --- scancel: the running runs stop cleanly, and the collect job still records them -------------
cat >"$tmp/long.yaml" <<EOF
name: slurm-cancel
scenario: $root/scenarios/uniform-low.yaml
set:   # an open-loop crawl of about 15 s: far from x_end when the job is cancelled
  time.t_end: 600
  target.cells: 1400
  estimator: {type: perfect}
  controller: {type: open_loop, velocity: 0.0005, power: 300}
seeds: [1, 2]
EOF
read -r array collect < <(cd "$tmp" && CURESIM=$curesim "$root/scripts/slurm/submit.sh" "$tmp/long.yaml" -o "$tmp/cancel")
[[ -n $array && -n $collect ]] || fail "submit.sh printed no job ids"
for ((i = 0; ; ++i)); do
  alive
  running=$(squeue --noheader --jobs="$array" --states=RUNNING --format=%i 2>/dev/null | wc -l)
  ((running == 2)) && break
  ((i < 120)) || fail "the 2 long tasks were not both running within 60 s"
  sleep 0.5
done
sleep 1
scancel "$array"
log "job array $array: both tasks running, cancelled"
for ((i = 0; ; ++i)); do
  alive
  pending=$(squeue --noheader --jobs="$array,$collect" --format=%i 2>/dev/null | wc -l)
  ((pending == 0)) && break
  ((i < 240)) || fail "cancelled jobs and their collect job not ended within 120 s"
  sleep 0.5
done
scontrol --oneliner show job "$collect" >"$tmp/collect-cancel.txt"
grep -q 'JobState=FAILED' "$tmp/collect-cancel.txt" ||
  fail "collect after cancel: expected FAILED (exit 1: runs stopped), got $(grep -o 'JobState=[A-Z_]* Reason=[^ ]*' "$tmp/collect-cancel.txt")"
if compgen -G "$tmp/cancel/run-*.h5*" >/dev/null; then
  fail "partial run files left: $(ls "$tmp/cancel")"
fi
for k in 0 1; do
  grep -q '^stopped: interrupted by a signal at t = ' "$tmp/cancel/run-000$k.status" ||
    fail "run-000$k.status: $(cat "$tmp/cancel/run-000$k.status" 2>&1)"
  grep -q "^run-000$k,.*,stopped: interrupted by a signal at t = " "$tmp/cancel/summary.csv" ||
    fail "summary.csv after cancel: $(cat "$tmp/cancel/summary.csv")"
done
log "cancelled runs: no run file, 'stopped' in their .status files and in the collect job's summary"
stop_daemons
log "daemons stopped; passed"
