#!/usr/bin/env python3
"""The DEKF's final estimate of panel runs over their interior against the truth, as a Markdown
table.

Usage: scripts/panel_estimate_table.py [--margin M] RUN.h5 ...
  The interior is that of scripts/panel_table.py: the scanned area less M (default 0.1 m) at each
  end of the passes and in from the first and the last pass; for the shipped panels x 0.3-1.1 m,
  y 0.2-0.4 m, cells every pass has passed by the end of the scan. Each row gives the largest
  relative error of the eta estimate (with its cell, the truth and the estimate there), its RMS,
  the fraction of cells within 10 %, and the RMS and largest error of the final monomer estimate.
  Works at output level full or final.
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

from panel_table import interior_rows_columns


def final(f, name):
    return f[name.replace("/", "/final_")][()] if name.replace("/", "/final_") in f else f[name][-1]


def interior_mask(f, margin):
    """The interior of scripts/panel_table.py as a (y, x) mask, with /x and /y."""
    rows, columns, _ = interior_rows_columns(f, margin)
    return np.outer(rows, columns), f["x"][()], f["y"][()]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--margin", type=float, default=0.1, help="m in from the scanned area")
    parser.add_argument("runs", nargs="+")
    args = parser.parse_args()
    print("| run | cells | eta max rel. error (x, y: truth, estimate) | eta RMS rel. error "
          "| within 10 % | monomer error RMS / max |")
    print("|---|---|---|---|---|---|")
    for path in args.runs:
        with h5py.File(path) as f:
            mask, x, y = interior_mask(f, args.margin)
            eta = f["plant/absorption"][()]
            eta_hat = final(f, "estimate/absorption")
            monomer_error = final(f, "plant/cure") - final(f, "estimate/cure")  # m = 1 - cure
        rel = np.where(mask, np.abs(eta_hat / eta - 1.0), -1.0)
        i, j = np.unravel_index(np.argmax(rel), rel.shape)
        inner = rel[mask]
        dm = monomer_error[mask]
        print(f"| {path} | {mask.sum()} | {inner.max():.4f} ({x[j]:.3f}, {y[i]:.3f}: "
              f"{eta[i, j]:.3f}, {eta_hat[i, j]:.3f}) | {np.sqrt(np.mean(inner**2)):.4f} "
              f"| {np.mean(inner <= 0.1):.4f} | {np.sqrt(np.mean(dm**2)):.4f} / "
              f"{np.abs(dm).max():.4f} |")


if __name__ == "__main__":
    main()
