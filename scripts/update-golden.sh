#!/usr/bin/env bash
# Regenerates the golden files of the regression test, tests/golden/NAME.h5, with the current
# build, from tests/golden/cases.txt (the list the test reads too). This is the only way the golden
# files are made.
#
# Legitimate only after an intended change of model, controller or estimator behaviour, reviewed by
# plotting before and after (the previous files are kept, and the script prints how they differ);
# never to make a failing golden test pass without understanding the change (README, "Comparing
# runs").
#
# Usage: scripts/update-golden.sh [BUILD_DIR]    (default build-tests/; configured and built here)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$root/build-tests}
golden_dir=$root/tests/golden

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j "$(nproc)" --target curesim >/dev/null
curesim=$build/app/curesim

previous=$(mktemp -d "${TMPDIR:-/tmp}/curesim-golden-previous.XXXXXX")
changed=0
while read -r name scenario rest; do
  [[ -z $name || $name == \#* ]] && continue
  read -r -a arguments <<<"$rest"
  target=$golden_dir/$name.h5
  [[ -f $target ]] && cp "$target" "$previous/$name.h5"
  # Relative paths, run from the root: the recorded command line does not name this checkout.
  (cd "$root" && "$curesim" run "$scenario" "${arguments[@]}" -o "tests/golden/$name.h5" --quiet)
  if [[ -f $previous/$name.h5 ]]; then
    if "$curesim" compare "$previous/$name.h5" "$target" \
        --tolerances "$golden_dir/tolerances.yaml" >"$previous/$name.txt"; then
      echo "$name.h5: regenerated, within tolerance of the previous file"
    else
      changed=1
      echo "$name.h5: regenerated, DIFFERS from the previous file:"
      grep -E '^(DIFFERS|MISSING|EXTRA|SHAPE|DTYPE)' "$previous/$name.txt" | sed 's/^/  /' || true
    fi
  else
    echo "$name.h5: written (no previous file)"
  fi
done <"$golden_dir/cases.txt"

du -ch "$golden_dir"/*.h5 | tail -n 1 | sed 's/total$/in tests\/golden\//'
echo "previous files and full reports: $previous"
if ((changed)); then
  echo "review before committing, e.g.:"
  echo "  python3 scripts/plot.py $previous/NAME.h5 -o /tmp/golden-before"
  echo "  python3 scripts/plot.py tests/golden/NAME.h5 -o /tmp/golden-after"
fi
