#!/usr/bin/env python3
"""The final cure of panel runs over their interior, as a Markdown table.

Usage: scripts/panel_table.py [--margin M] RUN.h5 ...
  The interior is the scanned area less M (default 0.1 m) at each end of the passes and in from
  the first and the last pass (the extent of /actuator/position_y): for the shipped panels
  x 0.3-1.1 m, y 0.2-0.4 m. Each row gives the interior's mean, RMS and maximum deviation from
  the set point, the run's own /metrics deviations (over the scanned area less the scenario's
  setpoint.margin: the same cells when that is M), the process time and the energy. Works at
  output level full or final.
"""
import argparse

try:
    import h5py
    import numpy as np
    import yaml
except ImportError:
    import system_python  # the interpreter on PATH lacks Debian's packages: use /usr/bin/python3
    system_python.reexec_if_not_system()
    raise


def final_cure(f):
    return f["plant/final_cure"][()] if "plant/final_cure" in f else f["plant/cure"][-1]


def interior_rows_columns(f, margin):
    """The interior's rows and columns (boolean over /y and /x) and the scenario. The passes'
    extent across is that of the lamp's recorded y (its turns run from one pass's y to the next)."""
    s = yaml.safe_load(f["input/scenario"][()].decode())
    a = s["actuator"]
    lamp_y = f["actuator/position_y"][()]
    x, y = f["x"][()], f["y"][()]
    columns = (x >= a["x_start"] + margin) & (x <= a["x_end"] - margin)
    rows = (y >= lamp_y.min() + margin) & (y <= lamp_y.max() - margin)
    return rows, columns, s


def interior(f, margin):
    """The final cure over the interior and the set point."""
    rows, columns, s = interior_rows_columns(f, margin)
    return final_cure(f)[np.ix_(rows, columns)], s["setpoint"]["cure"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--margin", type=float, default=0.1, help="m in from the scanned area")
    parser.add_argument("runs", nargs="+")
    args = parser.parse_args()
    print("| run | interior mean | interior RMS dev | interior max dev | /metrics RMS dev | "
          "/metrics max dev | process time [s] | energy [J] |")
    print("|---|---|---|---|---|---|---|---|")
    for run in args.runs:
        with h5py.File(run, "r") as f:
            cure, setpoint = interior(f, args.margin)
            m = f["metrics"].attrs
            dev = cure - setpoint
            print(f"| {run} | {cure.mean():.4f} | {np.sqrt(np.mean(dev ** 2)):.4f} | "
                  f"{np.abs(dev).max():.4f} | {m['cure_rms_deviation']:.4f} | "
                  f"{m['cure_max_deviation']:.4f} | {m['process_time']:.2f} | {m['energy']:.0f} |")


if __name__ == "__main__":
    main()
