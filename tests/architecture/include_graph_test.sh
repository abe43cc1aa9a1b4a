#!/usr/bin/env bash
# The include graph between the areas of lib/ is a DAG (scripts/check_include_graph.py), and the
# check does fail on a cycle: a copy of lib/ in which plant includes the loop is rejected, naming
# the cycle.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
check="$root/scripts/check_include_graph.py"

python3 "$check" "$root/lib"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cp -r "$root/lib" "$tmp/lib"
echo '#include "curesim/loop/closed_loop.hpp"' >> "$tmp/lib/plant/src/ir_camera.cpp"
if python3 "$check" "$tmp/lib" 2> "$tmp/err"; then
  echo "FAIL: an upward include (plant -> loop) passed the check" >&2
  exit 1
fi
grep -q "include cycle between areas: .*plant.*loop" "$tmp/err" || {
  echo "FAIL: the cycle was not named:" >&2; cat "$tmp/err" >&2; exit 1; }
echo "ok: the cycle was found: $(head -1 "$tmp/err")"
