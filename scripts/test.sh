#!/usr/bin/env bash
# The one command to test curesim from a fresh clone: installs what is missing, builds with the
# tests into build-tests/ and runs the whole suite with ctest. Exits non-zero on any failure.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

"$root/scripts/install-deps.sh" test
cmake -S "$root" -B "$root/build-tests" -DCMAKE_BUILD_TYPE=Release -DCURESIM_BUILD_TESTS=ON >/dev/null
cmake --build "$root/build-tests" -j "$(nproc)"
cd "$root/build-tests"
ctest --output-on-failure -j "$(nproc)" --timeout 600
