#!/usr/bin/env python3
"""Draws the paper's figures from one curesim run file.

    python3 scripts/plot.py RUN.h5 [-o DIR]

Writes PNGs into DIR (default: next to the run file, in RUN_plots/):
  cure_profiles.png  cure along x at three times with the source marked   (paper Fig. 3)
  final_cure.png     final cure with the set point and the absorption     (paper Figs. 5, 7)
  actuator.png       normalised power and velocity histories              (paper Figs. 4, 6, 8)
  estimate.png       estimate against truth, cure and absorption, with the estimate's +-2 std
                     band (runs with an estimator)
A panel's run (with cells across, at output level full or final) gets instead:
  panel_cure.png        heat map of the final cure, the set point's colour in the middle, the
                        path drawn over it
  panel_absorption.png  heat maps of the true absorption and of the final estimate
  actuator.png          power and speed along the path, and the pass the source is on
Needs Debian's python3-numpy, python3-h5py, python3-matplotlib and python3-yaml.
"""
import argparse
import os

try:
    import h5py
    import matplotlib
    import numpy as np
    import yaml
except ImportError:
    import system_python  # the interpreter on PATH lacks Debian's packages: use /usr/bin/python3
    system_python.reexec_if_not_system()
    raise

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    with h5py.File(path, "r") as f:
        run = {name: f[name][()] for name in (
            "x", "time", "plant/cure", "plant/absorption", "actuator/position",
            "actuator/velocity", "actuator/power", "estimate/cure", "estimate/absorption",
            "estimate/cure_std", "estimate/absorption_std")}
        scenario = yaml.safe_load(f["input/scenario"][()].decode())
        run["metrics"] = dict(f["metrics"].attrs)
    run["scenario"] = scenario
    return run


def scan_mask(run):
    a = run["scenario"]["actuator"]
    return (run["x"] >= a["x_start"]) & (run["x"] <= a["x_end"])


def plot_cure_profiles(run, out):
    t, x, cure, pos = run["time"], run["x"], run["plant/cure"], run["actuator/position"]
    setpoint = run["scenario"]["setpoint"]["cure"]
    fig, ax = plt.subplots(figsize=(7, 4))
    for frac, style in ((0.05, "r--"), (0.5, "g-."), (1.0, "b-")):
        k = min(len(t) - 1, int(round(frac * (len(t) - 1))))
        line, = ax.plot(x, cure[k], style, label=f"t = {t[k]:.2f} s")
        j = int(np.argmin(np.abs(x - pos[k])))
        ax.plot(pos[k], cure[k][j], "o", color=line.get_color(), markersize=9)
    ax.axhline(setpoint, color="k", lw=0.8, ls=":", label="set point")
    ax.set(xlabel="x [m]", ylabel="cure conversion [-]", ylim=(0, 1),
           title="Cure along the panel; the dot is the source")
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "cure_profiles.png"), dpi=120)
    plt.close(fig)


def plot_final_cure(run, out):
    x, cure = run["x"], run["plant/cure"][-1]
    setpoint = run["scenario"]["setpoint"]["cure"]
    mask = scan_mask(run)
    m = run["metrics"]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(x, cure, "b-", label="final cure")
    ax.axhline(setpoint, color="k", ls=":", label="set point")
    ax.axvspan(x[mask][0], x[mask][-1], color="0.92", zorder=0, label="scan range")
    ax.set(xlabel="x [m]", ylabel="cure conversion [-]", ylim=(0, 1),
           title=(f"Final cure: RMS dev {m['cure_rms_deviation']:.4f}, "
                  f"max dev {m['cure_max_deviation']:.4f}"))
    ax2 = ax.twinx()
    ax2.plot(x, run["plant/absorption"], "c-.", label="absorption eta")
    ax2.set(ylabel="absorption eta [-]", ylim=(0, 2))
    lines = ax.get_legend_handles_labels()
    lines2 = ax2.get_legend_handles_labels()
    ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], loc="lower right")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "final_cure.png"), dpi=120)
    plt.close(fig)


def plot_actuator(run, out, progress=None, speed_label="velocity / max",
                  progress_label="scan progress",
                  title="Intensity and velocity of the source", legend="lower center"):
    """Normalised power and velocity; `progress` (default: the position over the scan range)."""
    s = run["scenario"]
    t = run["time"]
    if progress is None:
        progress = ((run["actuator/position"] - s["actuator"]["x_start"]) /
                    (s["actuator"]["x_end"] - s["actuator"]["x_start"]))
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.step(t, run["actuator/power"] / s["source"]["power_max"], where="post", label="power / max")
    ax.step(t, run["actuator/velocity"] / s["actuator"]["velocity_max"], where="post",
            label=speed_label)
    ax.plot(t, progress, "k:", lw=0.8, label=progress_label)
    ax.set(xlabel="time [s]", ylabel="normalised [-]", ylim=(-0.05, 1.1), title=title)
    ax.legend(loc=legend)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "actuator.png"), dpi=120)
    plt.close(fig)


def plot_estimate(run, out):
    """Final estimate against truth, with the estimate's reported +-2 std band."""
    x = run["x"]
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for ax, truth, name, label, corner in (
            (a1, run["plant/cure"][-1], "cure", "true final cure", "upper right"),
            (a2, run["plant/absorption"], "absorption", "true eta", "lower right")):
        estimate, std = run["estimate/" + name][-1], run["estimate/" + name + "_std"][-1]
        ax.fill_between(x, estimate - 2 * std, estimate + 2 * std, color="r", alpha=0.2,
                        linewidth=0, label="estimate +- 2 std")
        ax.plot(x, truth, "b-", label=label)
        ax.plot(x, estimate, "r--", label="estimated")
        ax.legend(loc=corner)
    a1.set(ylabel="cure [-]", ylim=(0, 1))
    a2.set(xlabel="x [m]", ylabel="absorption eta [-]")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "estimate.png"), dpi=120)
    plt.close(fig)


def load_panel(f):
    """The final fields of a panel's run, at output level full or final."""
    def final(name):  # /plant/final_cure at level final, else the last record of /plant/cure
        group, item = name.split("/")
        final_name = f"{group}/final_{item}"
        return f[final_name][()] if final_name in f else f[name][-1]
    run = {name: f[name][()] for name in (
        "x", "y", "time", "actuator/position", "actuator/position_y", "actuator/arc_length",
        "actuator/velocity", "actuator/power")}
    run["cure"] = final("plant/cure")
    run["absorption"] = f["plant/absorption"][()]
    run["estimate_absorption"] = final("estimate/absorption")
    run["scenario"] = yaml.safe_load(f["input/scenario"][()].decode())
    run["metrics"] = dict(f["metrics"].attrs)
    return run


def panel_extent(run):
    x, y = run["x"], run["y"]
    dx, dy = x[1] - x[0], y[1] - y[0]
    return (x[0] - dx / 2, x[-1] + dx / 2, y[0] - dy / 2, y[-1] + dy / 2)


def draw_path(ax, run):
    ax.plot(run["actuator/position"], run["actuator/position_y"], "k-", lw=0.6, alpha=0.7,
            label="lamp path")


def plot_panel_cure(run, out):
    setpoint = run["scenario"]["setpoint"]["cure"]
    m = run["metrics"]
    spread = max(0.05, float(np.max(np.abs(run["cure"] - setpoint))))
    fig, ax = plt.subplots(figsize=(8, 4))
    image = ax.imshow(run["cure"], origin="lower", extent=panel_extent(run), cmap="RdBu_r",
                      vmin=setpoint - spread, vmax=setpoint + spread, aspect="equal")
    draw_path(ax, run)
    fig.colorbar(image, ax=ax, label="final cure [-]")
    ax.set(xlabel="x [m]", ylabel="y [m]",
           title=(f"Final cure (set point {setpoint} white): RMS dev "
                  f"{m['cure_rms_deviation']:.4f}, max dev {m['cure_max_deviation']:.4f}"))
    ax.legend(loc="upper right", fontsize="small")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "panel_cure.png"), dpi=120)
    plt.close(fig)


def plot_panel_absorption(run, out):
    fig, axes = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    lo = min(run["absorption"].min(), run["estimate_absorption"].min())
    hi = max(run["absorption"].max(), run["estimate_absorption"].max())
    for ax, field, title in ((axes[0], run["absorption"], "true absorption eta"),
                             (axes[1], run["estimate_absorption"], "final estimate of eta")):
        image = ax.imshow(field, origin="lower", extent=panel_extent(run), cmap="viridis",
                          vmin=lo, vmax=hi, aspect="equal")
        draw_path(ax, run)
        ax.set(ylabel="y [m]", title=title)
        fig.colorbar(image, ax=ax, label="eta [-]")
    axes[1].set(xlabel="x [m]")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "panel_absorption.png"), dpi=120)
    plt.close(fig)


def plot_panel_actuator(run, out):
    arc = run["actuator/arc_length"]
    plot_actuator(run, out, progress=arc / max(arc[-1], 1e-12),
                  speed_label="speed along the path / max",
                  progress_label="path progress (arc length)",
                  title="Intensity and speed of the source along its raster path",
                  legend="center right")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="curesim run file (.h5)")
    parser.add_argument("-o", "--out", help="output directory (default RUN_plots/)")
    args = parser.parse_args()
    out = args.out or os.path.splitext(args.run)[0] + "_plots"
    os.makedirs(out, exist_ok=True)
    with h5py.File(args.run, "r") as f:
        panel = "y" in f
        run = load_panel(f) if panel else None
    if panel:
        plot_panel_cure(run, out)
        plot_panel_absorption(run, out)
        plot_panel_actuator(run, out)
        print(out)
        return
    run = load(args.run)
    plot_cure_profiles(run, out)
    plot_final_cure(run, out)
    plot_actuator(run, out)
    if run["scenario"]["estimator"]["type"] != "perfect":
        plot_estimate(run, out)
    print(out)


if __name__ == "__main__":
    main()
