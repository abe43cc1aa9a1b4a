#!/usr/bin/env python3
"""The oracle, the closed loop (MPC on the DEKF estimate), the rule-based controller and the
open-loop scan tuned for nominal absorption, on the three shipped scenarios. Called by
scripts/compare-controllers.sh, which documents it:

    python3 scripts/compare_controllers.py --curesim BIN --root REPO --out DIR [--jobs N]
        [--plots IMG_DIR]

For each scenario it runs
  oracle: `controller.type=oracle` (docs/oracle.md), the schedule optimised on the truth;
  oracle-mpc-time: the same with its process time fixed to the closed loop's
          (`controller.oracle.process_time`), run once the closed loop's run is done;
  closed: the scenario as shipped;
  perfect: the closed loop with `estimator.type=perfect` (the MPC on the plant truth), which
          separates what the estimate costs from what the controller's formulation costs;
  rules:  `controller.type=rule_based`;
  open:   `controller.type=open_loop` at the scenario's `actuator.velocity_max`, with the power whose
          scan of a nominal panel (`target.absorption=1.0`, `estimator.type=perfect`) ends with a mean
          final cure (`/metrics@cure_mean`) at the set point, found by bisection on [0, power_max]
          (as NominalOpenLoopPower() in tests/runner/closed_loop_dekf_test.cpp). When even power_max
          falls short at full speed, the power is power_max and the velocity is bisected instead.
          The tuned scan then runs on the scenario's real panel with its estimator as shipped.
          The tuning is scripts/open_loop_tuning.py's.
It writes DIR/<scenario>-<kind>.h5, DIR/table.md (the markdown printed on stdout) and
DIR/<scenario>-oracle-mpc.png (the oracle's and the MPC's power and velocity on one figure; also
IMG_DIR/<scenario>.png with --plots). Needs Debian's python3-numpy, python3-h5py, python3-yaml
and python3-matplotlib.
"""
import argparse
import concurrent.futures
import os
import sys
import tempfile

try:
    import numpy as np
    from open_loop_tuning import RunError, num, resolve, tune_open_loop
    import open_loop_tuning
except ImportError:
    import system_python  # the interpreter on PATH lacks Debian's packages: use /usr/bin/python3
    system_python.reexec_if_not_system()
    raise

SCENARIOS = ("uniform-low", "uniform-high", "uneven")
INSET = 0.1              # m, the interior of the scan range: [x_start + INSET, x_end - INSET]


def interior(f, result):
    """The final cure over the interior, away from where the scan starts and stops. The cells are
    selected as the metrics select [x_start, x_end]: centre within the range, inclusive."""
    x, cure = f["x"][()], f["plant/cure"][-1]
    act = result["scenario"]["actuator"]
    inside = (x >= act["x_start"] + INSET) & (x <= act["x_end"] - INSET)
    dev = cure[inside] - result["scenario"]["setpoint"]["cure"]
    return {"interior": {"rms": float(np.sqrt(np.mean(dev ** 2))),
                         "max": float(np.max(np.abs(dev))),
                         "range": (act["x_start"] + INSET, act["x_end"] - INSET)}}


STATUS = {1: "converged", 2: "max evaluations", 5: "round-off limited or failed"}


def read(f, result):
    """The interior deviations, and the controller's first report (the oracle's optimisation)."""
    out = interior(f, result)
    out.update(oracle_status=int(f["controller/status"][0]),
               oracle_evaluations=int(f["controller/iterations"][0]))
    return out


def run(curesim, scenario, out, sets):
    return open_loop_tuning.run(curesim, scenario, out, sets, read=read)


def plot(results, out, name, img_dir):
    """The oracle's and the MPC's power and velocity over time, one figure."""
    import h5py
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax_p, ax_v) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for kind, style in (("oracle", "-"), ("closed", "--")):
        with h5py.File(os.path.join(out, "%s-%s.h5" % (name, kind)), "r") as f:
            t = f["time"][()]
            ax_p.step(t, f["actuator/power"][()], style, where="post", label=LABELS[kind])
            ax_v.step(t, f["actuator/velocity"][()], style, where="post", label=LABELS[kind])
    m_o = results[(name, "oracle")]["metrics"]
    m_c = results[(name, "closed")]["metrics"]
    ax_p.set_ylabel("power [W]")
    ax_v.set_ylabel("velocity [m/s]")
    ax_v.set_xlabel("time [s]")
    ax_p.set_title("%s: oracle RMS %.2g, max %.2g; MPC (dekf) RMS %.2g, max %.2g" % (
        name, m_o["cure_rms_deviation"], m_o["cure_max_deviation"], m_c["cure_rms_deviation"],
        m_c["cure_max_deviation"]))
    ax_p.legend(loc="best")
    for ax in (ax_p, ax_v):
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    paths = [os.path.join(out, name + "-oracle-mpc.png")]
    if img_dir:
        os.makedirs(img_dir, exist_ok=True)
        paths.append(os.path.join(img_dir, name + ".png"))
    for path in paths:
        fig.savefig(path, dpi=90)
    plt.close(fig)


def open_loop(curesim, root, out, name):
    scenario = os.path.join(root, "scenarios", name + ".yaml")
    with tempfile.TemporaryDirectory(dir=out, prefix=".tune-") as tmpdir:
        velocity, power, how, runs = tune_open_loop(curesim, scenario, resolve(curesim, scenario),
                                                    tmpdir, name)
    result = run(curesim, scenario, os.path.join(out, name + "-open.h5"),
                 ["controller.type=open_loop", "controller.velocity=" + num(velocity),
                  "controller.power=" + num(power)])
    result.update(velocity=float(num(velocity)), power=float(num(power)), how=how,
                  tuning_runs=runs)
    return result


def closed_loop(curesim, root, out, name):
    return run(curesim, os.path.join(root, "scenarios", name + ".yaml"),
               os.path.join(out, name + "-closed.h5"), [])


def variant(kind, sets):
    def run_variant(curesim, root, out, name):
        return run(curesim, os.path.join(root, "scenarios", name + ".yaml"),
                   os.path.join(out, "%s-%s.h5" % (name, kind)), sets)
    return run_variant


rule_based = variant("rules", ["controller.type=rule_based"])
oracle = variant("oracle", ["controller.type=oracle"])
perfect = variant("perfect", ["estimator.type=perfect"])


def oracle_at(curesim, root, out, name, process_time):
    return variant("oracle-mpc-time", ["controller.type=oracle",
                                       "controller.oracle.process_time=%r" % process_time])(
        curesim, root, out, name)


KINDS = ("oracle", "oracle-mpc-time", "closed", "perfect", "rules", "open")
LABELS = {"oracle": "oracle (truth, optimised schedule)",
          "oracle-mpc-time": "oracle at the MPC's process time",
          "closed": "closed loop (mpc + dekf)", "perfect": "mpc + perfect estimator",
          "rules": "rule-based (dekf)", "open": "open loop, nominal tuning"}


def g(value, digits=4):
    return "%.*g" % (digits, value)


def table(results):
    any_run = results[(SCENARIOS[0], "closed")]
    lines = ["The oracle (docs/oracle.md), the closed loop (MPC on the DEKF estimate, as shipped; "
             "and on the plant truth) and the rule-based controller (docs/rule-based.md, on the "
             "DEKF estimate) against the open-loop scan tuned for nominal absorption;",
             "seed %s, curesim git %s. Deviations are of the final cure from the set point over "
             "[x_start, x_end]." % (any_run["scenario"]["seed"], any_run["commit"] or "unknown"),
             "",
             "| scenario | set point | controller | scan | cure mean | RMS deviation "
             "| max deviation | process time [s] | energy [J] | status |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for name in SCENARIOS:
        for kind in KINDS:
            r = results[(name, kind)]
            m = r["metrics"]
            controller, scan = LABELS[kind], "-"
            if kind == "open":
                scan = "%s m/s, %s W" % (g(r["velocity"], 5), g(r["power"], 6))
            lines.append("| %s | %s | %s | %s | %.4f | %s | %s | %.2f | %.1f | %s |" % (
                name, g(r["scenario"]["setpoint"]["cure"]), controller, scan, m["cure_mean"],
                g(m["cure_rms_deviation"]), g(m["cure_max_deviation"]), m["process_time"],
                m["energy"], r["status"]))
    lines += ["", "Open loop / closed loop:", "",
              "| scenario | RMS deviation | max deviation | process time | energy |",
              "|---|---|---|---|---|"]
    for name in SCENARIOS:
        o, c = results[(name, "open")]["metrics"], results[(name, "closed")]["metrics"]
        lines.append("| %s | %.2f | %.2f | %.2f | %.2f |" % (
            name, o["cure_rms_deviation"] / c["cure_rms_deviation"],
            o["cure_max_deviation"] / c["cure_max_deviation"],
            o["process_time"] / c["process_time"], o["energy"] / c["energy"]))
    lines += ["", "MPC / oracle (the oracle's own process time, and the oracle at the MPC's):", "",
              "| scenario | MPC (dekf) RMS / oracle | MPC (dekf) RMS / oracle at MPC time "
              "| MPC (perfect) RMS / oracle | MPC (dekf) max / oracle | oracle process time / MPC "
              "| oracle solve [s] | oracle SLSQP status, evaluations |",
              "|---|---|---|---|---|---|---|---|"]
    for name in SCENARIOS:
        c = results[(name, "closed")]["metrics"]
        p = results[(name, "perfect")]["metrics"]
        o = results[(name, "oracle")]
        t = results[(name, "oracle-mpc-time")]["metrics"]
        om = o["metrics"]
        lines.append("| %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %s, %d |" % (
            name, c["cure_rms_deviation"] / om["cure_rms_deviation"],
            c["cure_rms_deviation"] / t["cure_rms_deviation"],
            p["cure_rms_deviation"] / om["cure_rms_deviation"],
            c["cure_max_deviation"] / om["cure_max_deviation"],
            om["process_time"] / c["process_time"], om["solve_time_max"],
            STATUS.get(o["oracle_status"], str(o["oracle_status"])), o["oracle_evaluations"]))
    lo, hi = any_run["interior"]["range"]
    lines += ["", "Final cure over the interior %g-%g m (%g m in from each end of the scan range; "
              "not a /metrics value):" % (lo, hi, INSET), "",
              "| scenario | controller | RMS deviation | max deviation |", "|---|---|---|---|"]
    for name in SCENARIOS:
        for kind in KINDS:
            i = results[(name, kind)]["interior"]
            lines.append("| %s | %s | %s | %s |" % (name, LABELS[kind], g(i["rms"]), g(i["max"])))
    lines += ["", "Open-loop tuning on the nominal panel (target.absorption=1.0, "
              "estimator.type=perfect, mean final cure = set point):", ""]
    for name in SCENARIOS:
        r = results[(name, "open")]
        lines.append("- %s: velocity %s m/s, power %s W (%s; %d tuning runs)" % (
            name, num(r["velocity"]), num(r["power"]), r["how"], r["tuning_runs"]))
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--curesim", required=True)
    parser.add_argument("--root", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--jobs", type=int, default=min(3, os.cpu_count() or 1))
    parser.add_argument("--plots", default="", help="also write the figures into this directory")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    table_path = os.path.join(args.out, "table.md")
    if os.path.exists(table_path):
        os.remove(table_path)          # a failed comparison leaves no table of an older one

    results = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        # The open-loop chains (bisection, sequential within a scenario) first: they are longest.
        futures = {pool.submit(open_loop, args.curesim, args.root, args.out, n): (n, "open")
                   for n in SCENARIOS}
        futures.update({pool.submit(closed_loop, args.curesim, args.root, args.out, n):
                        (n, "closed") for n in SCENARIOS})
        for kind, job in (("rules", rule_based), ("oracle", oracle), ("perfect", perfect)):
            futures.update({pool.submit(job, args.curesim, args.root, args.out, n): (n, kind)
                            for n in SCENARIOS})
        errors = []
        pending = set(futures)
        while pending:
            done, pending = concurrent.futures.wait(
                pending, return_when=concurrent.futures.FIRST_COMPLETED)
            for future in done:
                key = futures[future]
                try:
                    results[key] = future.result()
                except RunError as e:
                    errors.append("%s/%s: %s" % (key + (e,)))
                    continue
                if key[1] == "closed":  # the oracle at the MPC's process time
                    later = pool.submit(oracle_at, args.curesim, args.root, args.out, key[0],
                                        results[key]["metrics"]["process_time"])
                    futures[later] = (key[0], "oracle-mpc-time")
                    pending.add(later)
    if errors:
        for e in errors:
            print("compare-controllers: " + e, file=sys.stderr)
        return 1

    for name in SCENARIOS:
        plot(results, args.out, name, args.plots)
    text = table(results)
    with open(table_path, "w") as f:
        f.write(text)
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
