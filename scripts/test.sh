#!/usr/bin/env bash
# The one command to test curesim from a fresh clone: installs what is missing, builds with the
# tests into build-tests/ and runs the whole suite with ctest; then builds the debug-sanitize
# configuration (ASan + UBSan, no recovery) into build-sanitize/ and runs the suite again there,
# but for the script tests of shell paths and the fuzzers (already sanitized). Exits non-zero on
# any failure.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

"$root/scripts/install-deps.sh" test
cmake -S "$root" -B "$root/build-tests" -DCMAKE_BUILD_TYPE=Release -DCURESIM_BUILD_TESTS=ON >/dev/null
cmake --build "$root/build-tests" -j "$(nproc)"
(cd "$root/build-tests" && ctest --output-on-failure -j "$(nproc)" --timeout 900)

cmake -S "$root" -B "$root/build-sanitize" -DCMAKE_BUILD_TYPE=Debug -DCURESIM_SANITIZE=ON \
  -DCURESIM_BUILD_TESTS=ON -DCURESIM_BUILD_BENCH=OFF >/dev/null
cmake --build "$root/build-sanitize" -j "$(nproc)"
cd "$root/build-sanitize"
ctest --output-on-failure -j "$(nproc)" --timeout 900 \
  -E '^(Fuzz|SweepScripts|RunFile\.KillNine)'
