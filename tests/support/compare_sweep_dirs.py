#!/usr/bin/python3
"""Checks that two sweep directories hold the same results: the same run files, each with the
same datasets bit for bit (NaN equal to NaN), the same /input/scenario, /metrics and status,
apart from the wall-clock solve times and the provenance of creation (created, host); the same
summary.csv apart from its timing columns; the same summary-stats.csv. Every run must be finished.

Usage: compare_sweep_dirs.py EXPECTED_DIR ACTUAL_DIR RUN_COUNT
Exit code 0 when they match, 1 otherwise (every difference is printed). Needs h5py (Debian's
python3-h5py, so /usr/bin/python3).
"""
import csv
import io
import pathlib
import sys

import h5py
import numpy as np

TIMING_DATASETS = {"controller/solve_time"}
PROVENANCE = {"created", "host"}


def is_timing_metric(name):
    return name.startswith("solve_time")


def datasets(f):
    out = {}
    f.visititems(lambda name, obj: out.__setitem__(name, obj) if isinstance(obj, h5py.Dataset) else None)
    return out


def compare_run_files(expected, actual, problems):
    with h5py.File(expected, "r") as e, h5py.File(actual, "r") as a:
        de, da = datasets(e), datasets(a)
        if sorted(de) != sorted(da):
            problems.append(f"{actual}: datasets {sorted(set(de) ^ set(da))} on one side only")
        for name in sorted(set(de) & set(da)):
            if name in TIMING_DATASETS:
                continue
            x, y = de[name][()], da[name][()]
            if de[name].dtype != da[name].dtype or np.shape(x) != np.shape(y):
                problems.append(f"{actual}: /{name}: dtype or shape differs")
            elif de[name].dtype.kind == "f":
                if not np.array_equal(x, y, equal_nan=True):
                    problems.append(f"{actual}: /{name}: values differ")
            elif not np.array_equal(x, y):
                problems.append(f"{actual}: /{name}: values differ")
        me, ma = dict(e["metrics"].attrs), dict(a["metrics"].attrs)
        if sorted(me) != sorted(ma):
            problems.append(f"{actual}: /metrics attributes differ")
        for name in sorted(set(me) & set(ma)):
            if not is_timing_metric(name) and not (me[name] == ma[name] or (np.isnan(me[name]) and np.isnan(ma[name]))):
                problems.append(f"{actual}: /metrics@{name}: {ma[name]!r} != {me[name]!r}")
        re, ra = dict(e.attrs), dict(a.attrs)
        for name in sorted(set(re) | set(ra)):
            if name not in PROVENANCE and re.get(name) != ra.get(name):
                problems.append(f"{actual}: /@{name}: {ra.get(name)!r} != {re.get(name)!r}")
        if not str(re.get("status", "")).startswith(("complete", "incomplete")):
            problems.append(f"{expected}: status {re.get('status')!r} is not a finished status")


def summary_without_timing(path):
    rows = list(csv.reader(io.StringIO(path.read_text())))
    header = rows[0]
    timing = [i for i, name in enumerate(header) if is_timing_metric(name)]
    for row in rows[1:]:
        for i in timing:
            row[i] = ""
    return rows


def main():
    expected, actual, count = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]), int(sys.argv[3])
    problems = []
    names_e = sorted(p.name for p in expected.glob("run-*.h5"))
    names_a = sorted(p.name for p in actual.glob("run-*.h5"))
    if len(names_e) != count:
        problems.append(f"{expected}: {len(names_e)} run files, expected {count}")
    if names_e != names_a:
        problems.append(f"run files differ: {names_e} vs {names_a}")
    for name in sorted(set(names_e) & set(names_a)):
        compare_run_files(expected / name, actual / name, problems)
    leftovers = [p.name for p in actual.iterdir() if ".tmp" in p.name or p.suffix == ".status"]
    if leftovers:
        problems.append(f"{actual}: left behind: {leftovers}")
    se, sa = summary_without_timing(expected / "summary.csv"), summary_without_timing(actual / "summary.csv")
    if se != sa:
        problems.append(f"{actual}/summary.csv differs from {expected}/summary.csv (timing aside)")
    if len(sa) != count + 1:
        problems.append(f"{actual}/summary.csv: {len(sa) - 1} rows, expected {count}")
    status = sa[0].index("status") if sa and "status" in sa[0] else None
    for row in sa[1:]:
        if status is None or not row[status].startswith(("complete", "incomplete")):
            problems.append(f"{actual}/summary.csv: {row[0]} is not finished")
    stats_e, stats_a = expected / "summary-stats.csv", actual / "summary-stats.csv"
    if stats_e.exists() != stats_a.exists() or (stats_e.exists() and stats_e.read_text() != stats_a.read_text()):
        problems.append(f"{actual}/summary-stats.csv differs from {expected}'s")
    for p in problems:
        print("compare_sweep_dirs:", p)
    print(f"compare_sweep_dirs: {len(names_a)} run files and the summaries of {actual} "
          + ("match" if not problems else f"differ from {expected}: {len(problems)} problems"))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
