#!/usr/bin/env python3
"""Closed loop (MPC on the DEKF estimate) against the open-loop scan tuned for nominal absorption,
on the three shipped scenarios. Called by scripts/compare-controllers.sh, which documents it:

    python3 scripts/compare_controllers.py --curesim BIN --root REPO --out DIR [--jobs N]

For each scenario it runs
  closed: the scenario as shipped;
  open:   `controller.type=open_loop` at the scenario's `actuator.velocity_max`, with the power whose
          scan of a nominal panel (`target.absorption=1.0`, `estimator.type=perfect`) ends with a mean
          final cure (`/metrics@cure_mean`) at the set point, found by bisection on [0, power_max]
          (as NominalOpenLoopPower() in tests/runner/closed_loop_dekf_test.cpp). When even power_max
          falls short at full speed, the power is power_max and the velocity is bisected instead.
          The tuned scan then runs on the scenario's real panel with its estimator as shipped.
          The tuning is scripts/open_loop_tuning.py's.
It writes DIR/<scenario>-closed.h5, DIR/<scenario>-open.h5 and DIR/table.md (the markdown printed
on stdout). Needs Debian's python3-numpy, python3-h5py and python3-yaml.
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


def run(curesim, scenario, out, sets):
    return open_loop_tuning.run(curesim, scenario, out, sets, read=interior)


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


def rule_based(curesim, root, out, name):
    return run(curesim, os.path.join(root, "scenarios", name + ".yaml"),
               os.path.join(out, name + "-rules.h5"), ["controller.type=rule_based"])


KINDS = ("closed", "rules", "open")
LABELS = {"closed": "closed loop (mpc + dekf)", "rules": "rule-based (dekf)",
          "open": "open loop, nominal tuning"}


def g(value, digits=4):
    return "%.*g" % (digits, value)


def table(results):
    any_run = results[(SCENARIOS[0], "closed")]
    lines = ["Closed loop (MPC on the DEKF estimate, as shipped) and the rule-based controller "
             "(docs/rule-based.md, on the same estimate) against the open-loop scan tuned "
             "for nominal absorption;",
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
        futures.update({pool.submit(rule_based, args.curesim, args.root, args.out, n):
                        (n, "rules") for n in SCENARIOS})
        errors = []
        for future in concurrent.futures.as_completed(futures):
            try:
                results[futures[future]] = future.result()
            except RunError as e:
                errors.append("%s/%s: %s" % (futures[future] + (e,)))
    if errors:
        for e in errors:
            print("compare-controllers: " + e, file=sys.stderr)
        return 1

    text = table(results)
    with open(table_path, "w") as f:
        f.write(text)
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
