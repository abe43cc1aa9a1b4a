#!/usr/bin/env python3
"""A sweep's summary-stats.csv as a Markdown table: one row per point, its override columns, then
mean +- std and the 95th percentile of each metric asked for.

Usage: scripts/sweep_table.py DIR [METRIC ...]
  DIR     a sweep's output directory (holds summary-stats.csv)
  METRIC  metric names (default: cure_rms_deviation cure_max_deviation)
"""
import csv
import os
import sys


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    path = os.path.join(argv[1], "summary-stats.csv")
    metrics = argv[2:] or ["cure_rms_deviation", "cure_max_deviation"]
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        print(f"sweep_table: {path} has no rows", file=sys.stderr)
        return 1
    fields = list(rows[0].keys())
    keys = fields[1 : fields.index("runs")]
    # Only the override columns that vary between points.
    keys = [k for k in keys if len({r[k] for r in rows}) > 1]
    header = keys + ["runs"] + [f"{m} mean +- std (p95)" for m in metrics]
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for r in rows:
        cells = [r[k] for k in keys] + [f"{r['finished']}/{r['runs']}"]
        for m in metrics:
            mean, std, p95 = (r.get(f"{m}_{s}", "") for s in ("mean", "std", "p95"))
            cells.append(f"{float(mean):.4f} +- {float(std):.4f} ({float(p95):.4f})" if mean else "")
        print("| " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
