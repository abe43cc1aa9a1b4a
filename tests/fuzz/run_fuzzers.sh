#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz/ with clang (ASan + UBSan) and runs each: first once
# over its regression corpus (every input that once crashed, hung or exhausted memory), then for
# SECONDS of fuzzing from its seed corpus. Fails on any crash, sanitizer report, input slower than
# 5 s or over 2 GB. Exits 77 (skipped) when clang is not on the machine.
# Usage: tests/fuzz/run_fuzzers.sh SOURCE_DIR BUILD_DIR [SECONDS, default 20]
set -euo pipefail
source_dir=$1
build_dir=$2
seconds=${3:-20}
if ! command -v clang++ >/dev/null; then
  echo "clang++ not found: fuzzers skipped" >&2
  exit 77
fi

targets=(scenario override sweep tolerance)
# ccache, when there, makes the rebuild of a fresh build tree (CI) a matter of seconds.
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S "$source_dir" -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DCURESIM_BUILD_FUZZ=ON \
  -DCURESIM_BUILD_TESTS=OFF -DCURESIM_BUILD_BENCH=OFF "${launcher[@]}" >/dev/null
cmake --build "$build_dir" -j "$(nproc)" --target "${targets[@]/#/curesim_fuzz_}" >/dev/null

limits=(-timeout=5 -rss_limit_mb=2048 -malloc_limit_mb=2048)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$build_dir/artifacts"
for t in "${targets[@]}"; do
  fuzzer="$build_dir/tests/fuzz/curesim_fuzz_$t"
  echo "== $t: regression corpus"
  "$fuzzer" "${limits[@]}" "$source_dir/tests/fuzz/regressions/$t"/* 2>"$work/$t-regressions.log" || {
    tail -30 "$work/$t-regressions.log" >&2; exit 1; }
  echo "== $t: ${seconds} s of fuzzing"
  mkdir -p "$work/corpus-$t"
  cp "$source_dir/tests/fuzz/corpus/$t"/* "$work/corpus-$t/"
  "$fuzzer" "${limits[@]}" -max_total_time="$seconds" -max_len=4096 -print_final_stats=1 \
    -artifact_prefix="$build_dir/artifacts/$t-" "$work/corpus-$t" 2>"$work/$t-fuzz.log" || {
    tail -40 "$work/$t-fuzz.log" >&2; exit 1; }
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$work/$t-fuzz.log" | tr '\n' ' '
  echo
done
