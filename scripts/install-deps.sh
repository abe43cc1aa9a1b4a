#!/usr/bin/env bash
# Installs the Debian packages curesim needs, only those missing (non-interactive, as root).
# Usage: scripts/install-deps.sh [build|test|bench|parallel]   (build includes the static archives
# of HDF5, yaml-cpp, szip/libaec and zlib that the default build links, cmake/StaticDeps.cmake;
# test adds what the test suite needs: GNU parallel and a Slurm controller, node daemon, client
# and munge for the sweep tests, clang with libFuzzer for the fuzz test; bench adds GNU time for
# scripts/bench.sh; parallel is GNU parallel alone, for scripts/sweep-parallel.sh)
set -euo pipefail

packages=(cmake g++ make pkg-config git
          libeigen3-dev libnlopt-dev libyaml-cpp-dev libcli11-dev libhdf5-dev nlohmann-json3-dev
          libaec-dev zlib1g-dev
          python3 python3-numpy python3-h5py python3-matplotlib python3-yaml)
if [[ "${1:-build}" == test ]]; then
  packages+=(libgtest-dev libbenchmark-dev parallel slurmctld slurmd slurm-client munge
             clang libclang-rt-14-dev)
elif [[ "${1:-build}" == bench ]]; then
  packages+=(time)
elif [[ "${1:-build}" == parallel ]]; then
  packages=(parallel)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "curesim: installing ${missing[*]}" >&2
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
