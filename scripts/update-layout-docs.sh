#!/usr/bin/env bash
# Regenerates the run-file layout tables in README.md and docs/interfaces.md from the one
# description in lib/io (run_file_layout.cpp, printed by `curesim layout`): replaces what lies
# between the markers. The ctest test RunFileLayoutTable.DocsCarryTheCurrentTable fails until
# this has been run after a change of the table.
# Usage: scripts/update-layout-docs.sh [BUILD_DIR]   (default: build)
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$root/build}
table=$("$build/app/curesim" layout)
for doc in "$root/README.md" "$root/docs/interfaces.md"; do
  /usr/bin/python3 - "$doc" "$table" <<'PY'
import sys

path, table = sys.argv[1], sys.argv[2] + "\n"
begin_marker, end_marker = table.splitlines()[0], table.splitlines()[-1]
text = open(path, encoding="utf-8").read()
begin = text.index(begin_marker)
end = text.index(end_marker, begin) + len(end_marker) + 1
open(path, "w", encoding="utf-8").write(text[:begin] + table + text[end:])
PY
done
