#!/usr/bin/env bash
# The one command to run curesim from a fresh clone: installs what is missing, builds Release
# into build/, then runs `curesim run` with the arguments.
# Usage: scripts/run.sh SCENARIO.yaml [-o OUT.h5] [--set KEY=VALUE ...] [--seed N] [--quiet]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

if (($# == 0)); then
  echo "usage: scripts/run.sh SCENARIO.yaml [curesim run options]" >&2
  exit 2
fi

"$root/scripts/install-deps.sh" build
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release -DCURESIM_BUILD_TESTS=OFF >/dev/null
cmake --build "$root/build" -j "$(nproc)" --target curesim >/dev/null
exec "$root/build/app/curesim" run "$@"
