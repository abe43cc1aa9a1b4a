#!/usr/bin/env bash
# The one command to test curesim from a fresh clone: installs what is missing, builds with the
# tests into build-tests/ (Release, dependencies linked statically: CURESIM_STATIC_DEPS, the
# default) and runs the whole suite with ctest; then builds the debug-sanitize configuration
# (ASan + UBSan, no recovery, shared libraries) into build-sanitize/ and runs the suite again
# there, but for the script tests of shell paths, the fuzzers (already sanitized) and the whole
# shipped-panel runs (PanelScenario.*: their code runs there on small panels). So both
# link modes are tested. Exits non-zero on any failure.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

"$root/scripts/install-deps.sh" test
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi

# expect_shared BINARY N: fails unless ldd lists N of the three libraries that the static build
# links in (3: the shared build, 0: the static one).
expect_shared() {
  local listed
  listed=$(ldd "$1" | grep -cE '^\s*(libhdf5_serial|libyaml-cpp|libstdc\+\+)\.so' || true)
  if ((listed != $2)); then
    echo "test.sh: $1 loads $listed of libhdf5_serial, libyaml-cpp, libstdc++; expected $2:" >&2
    ldd "$1" >&2
    exit 1
  fi
}

cmake -S "$root" -B "$root/build-tests" -DCMAKE_BUILD_TYPE=Release -DCURESIM_BUILD_TESTS=ON \
  -DCURESIM_STATIC_DEPS=ON "${launcher[@]}" >/dev/null
cmake --build "$root/build-tests" -j "$(nproc)"
expect_shared "$root/build-tests/app/curesim" 0
(cd "$root/build-tests" && ctest --output-on-failure -j "$(nproc)" --timeout 900)

cmake -S "$root" -B "$root/build-sanitize" -DCMAKE_BUILD_TYPE=Debug -DCURESIM_SANITIZE=ON \
  -DCURESIM_BUILD_TESTS=ON -DCURESIM_BUILD_BENCH=OFF "${launcher[@]}" >/dev/null
cmake --build "$root/build-sanitize" -j "$(nproc)"
expect_shared "$root/build-sanitize/app/curesim" 3
cd "$root/build-sanitize"
ctest --output-on-failure -j "$(nproc)" --timeout 900 \
  -E '^(Fuzz|SweepScripts|RunFile\.KillNine|PanelScenario)'
