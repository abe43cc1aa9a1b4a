#!/usr/bin/env python3
"""Robustness of the closed loop to model error, on the three shipped scenarios. Called by
scripts/robustness-study.sh, which documents it:

    python3 scripts/robustness_study.py --curesim BIN --root REPO --out DIR [--jobs N] [--docs D]

The plant's truth is the scenario as shipped; the model (`model.*`, what the DEKF and the MPC
believe) is off. It runs
  one at a time: scenarios/sweeps/model-error-oat-<scenario>.yaml (the exact model, then each
          parameter at -delta and +delta) twice, with the defaults (the thermal gain G known, i.e.
          the model's) and with G estimated (estimator.dekf.thermal_gain_initial_std 0.1 and
          absorption_common_std 0.2, put into a copy of the sweep file, as `curesim sweep` takes
          no --set);
  the open-loop baseline of every case: the scan tuned on the model (scripts/open_loop_tuning.py
          on the scenario whose truth is the case's model values), run on the true plant;
  jointly: scenarios/sweeps/model-error-monte-carlo-<scenario>.yaml (500 samples, G estimated).
It writes the run files under DIR, and D/robustness.md and D/img/robustness-monte-carlo.png
(D: REPO/docs by default). Needs Debian's python3-numpy, python3-h5py, python3-matplotlib and
python3-yaml.
"""
import argparse
import concurrent.futures
import csv
import datetime
import hashlib
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import threading
import time

try:
    import matplotlib
    import numpy as np
    import open_loop_tuning
    from open_loop_tuning import NOMINAL, RunError, UnreachableSetpoint, num, resolve, \
        tune_open_loop
except ImportError:
    import system_python  # the interpreter on PATH lacks Debian's packages: use /usr/bin/python3
    system_python.reexec_if_not_system()
    raise

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SCENARIOS = ("uniform-low", "uniform-high", "uneven")
G_ESTIMATED = (("estimator.dekf.thermal_gain_initial_std", "0.1"),
               ("estimator.dekf.absorption_common_std", "0.2"))
# The factors of the thermal gain G = dH M_init / rho_c: their errors are G errors.
G_KEYS = ("model.material.enthalpy", "model.material.heat_capacity",
          "model.material.monomer_initial")
# Keys whose delta is an offset (unit, scale to it) rather than a fraction of the truth.
OFFSETS = {"model.source.distance": ("mm", 1e3), "model.material.ambient_temperature": ("K", 1.0)}
LONGER_T_END = 2.0  # open loop: t_end factor where no scan within t_end reaches the set point
MC_TARGET_RMS_P95 = 0.02   # joint Monte Carlo: 95th percentile of the uneven RMS deviation
MC_METRICS = (("cure_rms_deviation", "final-cure RMS deviation"),
              ("cure_max_deviation", "final-cure max deviation"),
              ("estimate_thermal_gain_error", "final G estimate / true G - 1"))
CONFIGS = ("defaults", "g-estimated")
START = time.monotonic()
PRINT_LOCK = threading.Lock()


def say(message):
    with PRINT_LOCK:
        print("[%6.1f s] %s" % (time.monotonic() - START, message), file=sys.stderr, flush=True)


def targets(scenario, key):
    """(RMS, max) target of a closed-loop run of scenario with the model error in key (None: the
    exact model), or None where none is stated (G errors on the uniform panels)."""
    g_error = key in G_KEYS
    if scenario == "uneven":
        return (0.02, 0.06) if g_error else (0.015, 0.045)
    return None if g_error else (0.01, 0.04)


class Counter:
    def __init__(self):
        self.runs = 0
        self.lock = threading.Lock()

    def add(self, n):
        with self.lock:
            self.runs += n


RUNS = Counter()


def run(curesim, scenario, out, sets, read=None):
    RUNS.add(1)
    return open_loop_tuning.run(curesim, scenario, out, sets, read)


# ---------------------------------------------------------------------------------------------
# Sweeps


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def sweep(curesim, sweep_file, out, jobs):
    """`curesim sweep SWEEP -o OUT -j JOBS`, from an empty OUT; the rows of OUT/summary.csv."""
    if os.path.isdir(out):
        shutil.rmtree(out)
    cmd = [curesim, "sweep", sweep_file, "-o", out, "-j", str(jobs), "-q"]
    began = time.monotonic()
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    summary = os.path.join(out, "summary.csv")
    rows = read_csv(summary) if os.path.exists(summary) else []
    RUNS.add(len(rows))
    if proc.returncode != 0:
        bad = ["%s: %s" % (r["run_id"], r["status"]) for r in rows
               if r["status"] != "complete" and not r["status"].startswith("incomplete")]
        raise RunError("%s\n  exit %d: %s%s" % (" ".join(cmd), proc.returncode,
                                               proc.stderr.strip(),
                                               "".join("\n  " + b for b in bad)))
    say("%s: %d runs in %.1f s" % (os.path.relpath(summary), len(rows),
                                   time.monotonic() - began))
    return rows


def g_estimated_copy(sweep_file, dst):
    """A copy of sweep_file with the G-estimated configuration as its `set:` (the file has none),
    its scenario made absolute, so that it can live in dst."""
    with open(sweep_file) as f:
        content = f.read()
    if re.search(r"^set:", content, re.M):
        raise RunError("%s already has a set: section; merge the G-estimated keys by hand"
                       % sweep_file)
    match = re.search(r"^scenario:\s*(\S+)\s*$", content, re.M)
    if not match:
        raise RunError("%s: no scenario: line" % sweep_file)
    scenario = os.path.normpath(os.path.join(os.path.dirname(sweep_file), match.group(1)))
    block = "scenario: %s\nset:\n%s" % (scenario, "".join("  %s: %s\n" % kv for kv in G_ESTIMATED))
    content = content[:match.start()] + block.rstrip("\n") + content[match.end():]
    content = re.sub(r"^name:\s*(\S+)", r"name: \1-g-estimated", content, flags=re.M)
    with open(dst, "w") as f:
        f.write("# Generated by scripts/robustness_study.py from %s with the thermal gain G "
                "estimated.\n" % sweep_file + content)
    return dst


def model_case(row, columns):
    """(key, value text) of the model error a summary row sets; (None, None) for the exact model."""
    set_keys = [k for k in columns if k.startswith("model.") and row[k] != ""]
    if len(set_keys) > 1:
        raise RunError("run %s sets %s: a one-at-a-time case sets one key" % (row["run_id"],
                                                                              set_keys))
    return (set_keys[0], row[set_keys[0]]) if set_keys else (None, None)


def check_g_estimated(rows, where):
    for key, value in G_ESTIMATED:
        if any(r.get(key) is None or float(r[key]) != float(value) for r in rows):
            raise RunError("%s: not every run has %s = %s" % (where, key, value))


# ---------------------------------------------------------------------------------------------
# The open-loop baseline tuned on the model


def truth_sets(key, value):
    """The --set that makes the case's model value the truth (model.material.X -> material.X)."""
    return [] if key is None else [key[len("model."):] + "=" + value]


def cure_digest(f, result):
    return {"cure_digest": hashlib.sha256(f["plant/cure"][()].tobytes()).hexdigest()}


def open_loop_baseline(curesim, root, out, jobs, cases):
    """For every (scenario, case): the scan tuned on the model and its run on the true plant.

    The cure does not depend on the thermal parameters (docs/model.md: temperature does not feed
    back into the kinetics), so cases whose model differs from another only in them need no
    tuning of their own. Rather than trusting that, every case gets one probe, the first tuning
    run (full power at full speed on its model's nominal panel), and cases whose probe gives a
    bit-identical /plant/cure history share one tuning: the nominal's is reused, not re-tuned."""
    if os.path.isdir(os.path.join(out, "open-loop")):
        shutil.rmtree(os.path.join(out, "open-loop"))
    os.makedirs(os.path.join(out, "open-loop"))
    tmpdir = tempfile.mkdtemp(dir=out, prefix=".tune-")
    scenario_file = {s: os.path.join(root, "scenarios", s + ".yaml") for s in SCENARIOS}
    shipped = {s: resolve(curesim, scenario_file[s]) for s in SCENARIOS}
    try:
        with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
            def probe(s, case):
                v_max = shipped[s]["actuator"]["velocity_max"]
                p_max = shipped[s]["source"]["power_max"]
                sets = truth_sets(case["key"], case["value"]) + NOMINAL + [
                    "controller.type=open_loop", "controller.velocity=" + num(v_max),
                    "controller.power=" + num(p_max)]
                path = os.path.join(tmpdir, "%s-%s-probe.h5" % (s, case["id"]))
                return run(curesim, scenario_file[s], path, sets, cure_digest)["cure_digest"]

            digests = gather(pool, {(s, c["id"]): (probe, s, c) for s in SCENARIOS
                                    for c in cases[s]})
            # One tuning per distinct probe, on the first case (the nominal first) that has it.
            groups = {}
            for s in SCENARIOS:
                for c in cases[s]:
                    groups.setdefault((s, digests[(s, c["id"])]), []).append(c)
            say("open loop: %d cases, %d distinct models to tune (probe runs done)"
                % (len(digests), len(groups)))

            def tune(s, first):
                sets = truth_sets(first["key"], first["value"])
                name = "%s-%s" % (s, first["id"])
                t_end = ""
                try:
                    v, p, how, runs = tune_open_loop(curesim, scenario_file[s],
                                                     resolve(curesim, scenario_file[s], sets),
                                                     tmpdir, name, sets)
                except UnreachableSetpoint as e:
                    # Even power_max at the slowest speed that ends within t_end falls short on
                    # this model: the engineer would let the line run longer. Tune again, and run
                    # the scan on the true plant, with LONGER_T_END times the scenario's t_end.
                    RUNS.add(e.runs)
                    t_end = num(LONGER_T_END * shipped[s]["time"]["t_end"])
                    sets = sets + ["time.t_end=" + t_end]
                    v, p, how, runs = tune_open_loop(curesim, scenario_file[s],
                                                     resolve(curesim, scenario_file[s], sets),
                                                     tmpdir, name, sets)
                    runs += e.runs
                RUNS.add(runs)
                say("open loop: %s %s tuned in %d runs: %s m/s, %s W%s"
                    % (s, label(first["key"], first["value"], shipped[s]), runs, num(v), num(p),
                       ", t_end %s s" % g(float(t_end)) if t_end else ""))
                return {"velocity": num(v), "power": num(p), "t_end": t_end, "how": how,
                        "tuning_runs": runs, "tuned_on": first["id"]}

            tuned = gather(pool, {key: (tune, key[0], members[0])
                                  for key, members in groups.items()})
            scans = {}
            for (s, digest), scan in tuned.items():
                for c in groups[(s, digest)]:
                    scans[(s, c["id"])] = scan

            def on_truth(s, velocity, power, t_end):
                path = os.path.join(out, "open-loop", "%s-v%s-p%s.h5" % (s, velocity, power))
                return run(curesim, scenario_file[s], path,
                           ["controller.type=open_loop", "controller.velocity=" + velocity,
                            "controller.power=" + power, "estimator.type=perfect"]
                           + (["time.t_end=" + t_end] if t_end else []))

            distinct = {scan_key(s, scan) for (s, _), scan in scans.items()}
            truth_runs = gather(pool, {k: (on_truth,) + k for k in distinct})
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)
    say("open loop: %d scans run on the true plant" % len(truth_runs))
    results = {}
    for (s, case_id), scan in scans.items():
        results[(s, case_id)] = dict(scan, result=truth_runs[scan_key(s, scan)])
    return results


def scan_key(s, scan):
    return (s, scan["velocity"], scan["power"], scan["t_end"])


def gather(pool, jobs):
    """{key: fn(*args)} for jobs {key: (fn, *args)} run in pool; every failure reported, then
    RunError."""
    futures = {pool.submit(job[0], *job[1:]): key for key, job in jobs.items()}
    results, errors = {}, []
    for future in concurrent.futures.as_completed(futures):
        try:
            results[futures[future]] = future.result()
        except RunError as e:
            errors.append("%s: %s" % ("/".join(map(str, futures[future])), e))
    if errors:
        raise RunError("\n".join(errors))
    return results


# ---------------------------------------------------------------------------------------------
# Tables and text


def short(key):
    return key.split(".")[-1] if key else "exact model"


def truth_value(key, resolved):
    section, name = key.split(".")[1:]
    return float(resolved[section][name])


def delta_text(key, value, resolved):
    """The case's model value against the truth: `-10 %`, `+5 mm`."""
    truth = truth_value(key, resolved)
    if key in OFFSETS:
        unit, scale = OFFSETS[key]
        return "%+.3g %s" % ((float(value) - truth) * scale, unit)
    return "%+.3g %%" % (100.0 * (float(value) / truth - 1.0))


def label(key, value, resolved):
    return "exact model" if key is None else "%s %s" % (short(key), delta_text(key, value,
                                                                              resolved))


def g(value, digits=4):
    return ("%.*g" % (digits, value)).replace("e+0", "e").replace("e+", "e")


def cell(value, target):
    """A deviation, bold with the footnote mark when it misses target (None: no target)."""
    text = g(value)
    return "**%s**[^miss]" % text if target is not None and value > target else text


def oat_table(s, cases, closed, open_loop, resolved):
    lines = ["| model error | model value (truth) | defaults RMS | defaults max | G est. RMS "
             "| G est. max | G est. final G error | open loop RMS | open loop max "
             "| open-loop scan (tuned on the model) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for c in cases:
        t = targets(s, c["key"])
        t_rms, t_max = t if t else (None, None)
        d = closed[("defaults", s)][c["id"]]
        e = closed[("g-estimated", s)][c["id"]]
        o = open_loop[(s, c["id"])]
        om = o["result"]["metrics"]
        value = "-" if c["key"] is None else "%s (%s)" % (c["value"],
                                                          g(truth_value(c["key"], resolved), 6))
        notes = "".join("[^status]" for r in (d, e) if r["status"] != "complete")
        if o["result"]["status"] != "complete":
            notes += "[^status]"
        scan = "%s m/s, %s W" % (g(float(o["velocity"]), 5), g(float(o["power"]), 5))
        if o["t_end"]:
            scan += ", t_end %s s[^t_end]" % g(float(o["t_end"]))
        lines.append("| %s%s | %s | %s | %s | %s | %s | %+.3f | %s | %s | %s |" % (
            label(c["key"], c["value"], resolved), notes, value,
            cell(float(d["cure_rms_deviation"]), t_rms),
            cell(float(d["cure_max_deviation"]), t_max),
            cell(float(e["cure_rms_deviation"]), t_rms),
            cell(float(e["cure_max_deviation"]), t_max),
            float(e["estimate_thermal_gain_error"]),
            g(om["cure_rms_deviation"]), g(om["cure_max_deviation"]), scan))
    return lines


def misses(s, key, row):
    """Whether a closed-loop summary row of scenario s with the model error in key misses its
    target; None where there is none."""
    t = targets(s, key)
    if t is None:
        return None
    return float(row["cure_rms_deviation"]) > t[0] or float(row["cure_max_deviation"]) > t[1]


def calibration_lines(s, cases, closed, resolved):
    """Which parameters' errors the closed loop does not tolerate, from the data."""
    lines = ["**Must be calibrated** (a parameter whose error at -delta or +delta misses its "
             "target), and the largest closed-loop RMS deviations (worst sign per parameter):", ""]
    for config, name in (("defaults", "G known (defaults)"), ("g-estimated", "G estimated")):
        rows = closed[(config, s)]
        missing, worst, untargeted = [], {}, set()
        for c in cases:
            if c["key"] is None:
                continue
            r = rows[c["id"]]
            rms = float(r["cure_rms_deviation"])
            if rms > worst.get(c["key"], (-1.0,))[0]:
                worst[c["key"]] = (rms, float(r["cure_max_deviation"]), c)
            miss = misses(s, c["key"], r)
            if miss is None:
                untargeted.add(c["key"])
            elif miss and short(c["key"]) not in missing:
                missing.append(short(c["key"]))
        ranked = sorted(worst.values(), key=lambda w: -w[0])[:3]
        text = "- %s: %s. Largest: %s" % (
            name, ", ".join("`%s`" % m for m in missing) if missing else "none",
            ", ".join("%s (RMS %s, max %s)" % (label(c["key"], c["value"], resolved),
                                               g(rms, 3), g(mx, 3)) for rms, mx, c in ranked))
        if untargeted:
            text += ". The G errors, which have no target on this panel, reach RMS %s" % g(
                max(worst[k][0] for k in untargeted), 3)
        lines.append(text + ".")
    return lines


def summary_lines(cases, closed, mc):
    """How many one-at-a-time cases meet their targets, per scenario and configuration, and the
    Monte Carlo's target."""
    lines = ["| scenario | cases with a target | within it, defaults | within it, G estimated "
             "| joint MC: p95 of the RMS |", "|---|---|---|---|---|"]
    for s in SCENARIOS:
        counted = [c for c in cases[s] if targets(s, c["key"]) is not None]
        within = {config: sum(not misses(s, c["key"], closed[(config, s)][c["id"]])
                              for c in counted) for config in CONFIGS}
        p95 = mc[s]["stats"]["cure_rms_deviation"]["p95"]
        if s == "uneven":
            p95_text = "%s (target %g: %s)" % (g(p95), MC_TARGET_RMS_P95,
                                               "met" if p95 <= MC_TARGET_RMS_P95 else "missed")
        else:
            p95_text = "%s (no target)" % g(p95)
        lines.append("| %s | %d of %d | %d | %d | %s |" % (
            s, len(counted), len(cases[s]), within["defaults"], within["g-estimated"], p95_text))
    return lines


def pair(a, b):
    """Two correlations as `+0.41 / -0.08`, without a `-0.00`."""
    return " / ".join("%+.2f" % (c if abs(c) >= 0.005 else 0.0) for c in (a, b))


def spearman(x, y):
    rx = np.argsort(np.argsort(x)).astype(float)
    ry = np.argsort(np.argsort(y)).astype(float)
    return float(np.corrcoef(rx, ry)[0, 1])


def mc_analysis(rows, stats_rows, resolved, where):
    """Arrays of the Monte Carlo's metrics and draws, and its percentiles, checked against
    curesim's summary-stats.csv."""
    finished = [r for r in rows if r["cure_rms_deviation"] != ""]
    if len(finished) != len(rows):
        raise RunError("%s: %d of %d runs did not finish" % (where, len(rows) - len(finished),
                                                             len(rows)))
    data = {k: np.array([float(r[k]) for r in rows]) for k, _ in MC_METRICS}
    draws = {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k.startswith("model.")}
    stats = {}
    for k, _ in MC_METRICS:
        a = data[k]
        stats[k] = {"mean": a.mean(), "p5": np.percentile(a, 5), "p50": np.percentile(a, 50),
                    "p95": np.percentile(a, 95), "max": a.max()}
        for name in ("mean", "p5", "p50", "p95"):
            theirs = float(stats_rows[0]["%s_%s" % (k, name)])
            if not np.isclose(stats[k][name], theirs, rtol=1e-9, atol=1e-15):
                raise RunError("%s: %s_%s %r here, %r in summary-stats.csv"
                               % (where, k, name, stats[k][name], theirs))
    m = resolved["material"]
    g_true = m["enthalpy"] * m["monomer_initial"] / m["heat_capacity"]
    g_model = (draws["model.material.enthalpy"] * draws["model.material.monomer_initial"]
               / draws["model.material.heat_capacity"])
    statuses = {}
    for r in rows:
        status = "complete" if r["status"] == "complete" else r["status"].split(":")[0]
        statuses[status] = statuses.get(status, 0) + 1
    return {"data": data, "draws": draws, "stats": stats, "g_error": g_model / g_true - 1.0,
            "statuses": statuses, "runs": len(rows)}


def draw_error(m, key, resolved):
    """A Monte Carlo's drawn errors of key, model against truth: in its OFFSETS unit, or in %."""
    truth = truth_value(key, resolved)
    if key in OFFSETS:
        unit, scale = OFFSETS[key]
        return (m["draws"][key] - truth) * scale, unit
    return 100.0 * (m["draws"][key] / truth - 1.0), "%"


def rank_correlations(m, key, resolved):
    """Spearman's rank correlation of the final-cure RMS with the drawn error of key, signed and
    in magnitude (an error either way may hurt)."""
    error, _ = draw_error(m, key, resolved)
    rms = m["data"]["cure_rms_deviation"]
    return spearman(error, rms), spearman(np.abs(error), rms)


def strongest_draw(m, resolved):
    """The drawn key whose error, signed or in magnitude, the final-cure RMS follows most."""
    return max(m["draws"], key=lambda k: max(map(abs, rank_correlations(m, k, resolved))))


def plot(mc, resolved, path):
    colours = {"uniform-low": "tab:blue", "uniform-high": "tab:green", "uneven": "tab:red"}
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.8))
    ax = axes[0]
    for s in SCENARIOS:
        a = np.sort(mc[s]["data"]["cure_rms_deviation"])
        ax.step(a, np.arange(1, a.size + 1) / a.size, where="post", color=colours[s],
                label="%s (p95 %s)" % (s, g(mc[s]["stats"]["cure_rms_deviation"]["p95"], 3)))
    ax.axvline(MC_TARGET_RMS_P95, color="k", ls="--", lw=1,
               label="uneven target: p95 <= %g" % MC_TARGET_RMS_P95)
    ax.axhline(0.95, color="0.6", ls=":", lw=1)
    ax.set_xlabel("final-cure RMS deviation")
    ax.set_ylabel("fraction of samples")
    ax.set_title("empirical CDF over %d joint model errors" % mc["uneven"]["runs"])
    ax.legend(fontsize=8, loc="lower right")
    ax = axes[1]
    for s in SCENARIOS:
        ax.scatter(100 * mc[s]["g_error"], mc[s]["data"]["cure_rms_deviation"], s=6,
                   alpha=0.5, color=colours[s], label=s)
    ax.axhline(MC_TARGET_RMS_P95, color="k", ls="--", lw=1)
    ax.set_xlabel("drawn G error: model G / true G - 1 [%]")
    ax.set_ylabel("final-cure RMS deviation")
    ax.set_title("RMS against the model's G error (G estimated)")
    ax.legend(fontsize=8)
    ax = axes[2]
    key = strongest_draw(mc["uneven"], resolved["uneven"])
    for s in SCENARIOS:
        error, unit = draw_error(mc[s], key, resolved[s])
        ax.scatter(error, mc[s]["data"]["cure_rms_deviation"], s=6, alpha=0.5,
                   color=colours[s], label=s)
    ax.axhline(MC_TARGET_RMS_P95, color="k", ls="--", lw=1)
    ax.set_xlabel("drawn %s error: model %s [%s]"
                  % (short(key), "- truth" if key in OFFSETS else "/ truth - 1", unit))
    ax.set_ylabel("final-cure RMS deviation")
    ax.set_title("RMS against the %s error (most telling draw)" % short(key))
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def git(root, *args):
    proc = subprocess.run(["git", "-C", root] + list(args), stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True)
    return proc.stdout.strip() if proc.returncode == 0 else ""


def document(root, jobs, build, out, cases, closed, open_loop, mc, resolved, wall, cpu, commit):
    today = datetime.datetime.now(datetime.timezone.utc).date().isoformat()
    lines = [
        "# Robustness to model error",
        "",
        "<!-- generated by scripts/robustness-study.sh; re-run it, don't edit this file -->",
        "",
        "How far the closed loop (MPC on the DEKF estimate) holds the final cure when what it "
        "believes about the material and the lamp is wrong. The plant's truth is each shipped "
        "scenario as it is (`material`, `source`); the model (`model.material.*`, "
        "`model.source.*`, README \"Truth and model\") that the estimator and the controller "
        "compute with is set apart from it. Every figure here comes from one command; re-run it "
        "to regenerate this page and its plot:",
        "",
        "```sh",
        "scripts/robustness-study.sh        # [BUILD_DIR, default build-tests] "
        "[OUT_DIR, default results/robustness]",
        "```",
        "",
        "Measured %s, curesim git %s (`%s`, Release), JOBS=%d on %d CPUs: %d curesim runs in "
        "%.0f s of wall time, %.0f s of CPU time (user + system, of the script and its "
        "processes; the wall time also depends on what else the machine runs)."
        % (today, commit, os.path.relpath(build, root), jobs, os.cpu_count() or 1, RUNS.runs,
           wall, cpu),
        "",
        "## What runs",
        "",
        "- **One at a time** (`scenarios/sweeps/model-error-oat-<scenario>.yaml`, 23 runs each): "
        "the exact model, then one model parameter at a time at truth -delta and +delta. "
        "Each sweep runs twice:",
        "  - **defaults**: the thermal gain G = dH M_init / rho_c is the model's, known "
        "(`estimator.dekf.thermal_gain_initial_std` 0);",
        "  - **G estimated**: the DEKF estimates G online (`estimator.dekf."
        "thermal_gain_initial_std=0.1` with `absorption_common_std=0.2`). `curesim sweep` takes "
        "no `--set`, so the script runs a copy of the sweep file with these two keys as its "
        "`set:` (`OUT_DIR/sweeps/`). The column \"final G error\" is "
        "`/metrics@estimate_thermal_gain_error`, the final G estimate / true G - 1.",
        "- **Open loop tuned on the model**, the baseline: the engineer computes the open-loop "
        "scan from what they believe. The scan is tuned as in docs/results.md (bisection of the "
        "power at `velocity_max`, or of the velocity at `power_max` where full power at full "
        "speed falls short, for a mean final cure at the set point on a nominal panel, "
        "`scripts/open_loop_tuning.py`), but on a scenario whose truth is the case's model "
        "values (`model.material.X` applied as `material.X`). That scan then runs on the true "
        "plant, the scenario as shipped (the estimator does not act on it: `perfect`). The cure "
        "does not depend on the thermal parameters (docs/model.md: temperature does not feed "
        "back into the kinetics); the script checks this rather than assuming it. Each case "
        "gets one probe run (its first tuning run), and cases whose probe gives a "
        "bit-identical cure history share one tuning, the nominal's where they match it.",
        "- **Joint Monte Carlo** (`scenarios/sweeps/model-error-monte-carlo-<scenario>.yaml`): "
        "500 samples, all 11 model parameters drawn together, each **uniform** over its "
        "one-at-a-time range [truth - delta, truth + delta] (uniform because delta is a "
        "tolerance band, not a measured spread), by latin hypercube (sample seed 2027, the same "
        "draws on the three panels), with G estimated.",
        "- Camera noise: each scenario's own seed (1) throughout; the deviations are those of "
        "`/metrics`, the final cure against the set point over the cells in [x_start, x_end].",
        "",
        "The ranges (model values; truth as shipped):",
        "",
        "| parameter | truth | -delta | +delta |",
        "|---|---|---|---|",
    ]
    ranges = {}
    for c in cases["uneven"]:
        if c["key"] is not None:
            ranges.setdefault(c["key"], []).append(c["value"])
    for key, values in ranges.items():
        lo, hi = sorted(values, key=float)
        lines.append("| `%s` | %s | %s (%s) | %s (%s) |" % (
            key, g(truth_value(key, resolved["uneven"]), 6), lo,
            delta_text(key, lo, resolved["uneven"]), hi, delta_text(key, hi, resolved["uneven"])))
    lines += [
        "",
        "## Targets",
        "",
        "Of the closed loop's final-cure deviations, for a model error within the ranges above:",
        "",
        "- errors other than G's: uneven RMS <= 0.015 and max <= 0.045; uniform RMS <= 0.01 and "
        "max <= 0.04 (the exact model is held to these too);",
        "- G errors (`enthalpy`, `heat_capacity`, `monomer_initial`): uneven RMS <= 0.02 and "
        "max <= 0.06; no target is stated for the uniform panels, whose G-error cells are "
        "not marked;",
        "- joint Monte Carlo: the 95th percentile of the uneven RMS <= %g." % MC_TARGET_RMS_P95,
        "",
        "In the tables a closed-loop cell that misses its target is **bold** with a footnote. "
        "The open loop is the baseline and is held to no target.",
        "",
        "## Summary",
        "",
    ]
    lines += summary_lines(cases, closed, mc)
    lines += [
        "",
        "## One parameter at a time",
        "",
    ]
    has_status_note = longer_t_end = False
    for s in SCENARIOS:
        sp = resolved[s]["setpoint"]["cure"]
        lines += ["### %s (set point %g)" % (s, sp), ""]
        table = oat_table(s, cases[s], closed, open_loop, resolved[s])
        has_status_note |= any("[^status]" in t for t in table)
        lines += table
        lines += [""] + calibration_lines(s, cases[s], closed, resolved[s]) + [""]
        tunings = list({o["tuned_on"]: o for (sc, _), o in open_loop.items()
                        if sc == s}.values())
        by_power = sum(o["how"].startswith("power bisected") for o in tunings)
        lines += ["Open-loop tuning: %d distinct models (cases whose probe gives the same cure "
                  "share one) in %d tuning runs; the power bisected at `velocity_max` for %d of "
                  "them, the velocity at `power_max` for %d (where `power_max` at full speed "
                  "falls short of the set point)." % (
                      len(tunings), sum(o["tuning_runs"] for o in tunings), by_power,
                      len(tunings) - by_power), ""]
        longer_t_end |= any(o["t_end"] for o in tunings)
    lines += ["[^miss]: Misses its target (section Targets)."]
    if has_status_note:
        lines += ["[^status]: A run of this row ended without reaching `x_end` "
                  "(its `/@status` is not `complete`); its deviations are those of a scan cut "
                  "short."]
    if longer_t_end:
        lines += ["[^t_end]: On this model not even `power_max` at the slowest speed that ends "
                  "the scan within the scenario's `t_end` reaches the set point on the nominal "
                  "panel: the line is let run longer. The scan is tuned, and run on the true "
                  "plant, with `time.t_end` %g times the scenario's." % LONGER_T_END]
    lines += ["", "## Joint Monte Carlo (G estimated)", ""]
    p95 = mc["uneven"]["stats"]["cure_rms_deviation"]["p95"]
    lines += ["Target: the 95th percentile of the uneven final-cure RMS <= %g. Measured: %s, %s."
              % (MC_TARGET_RMS_P95, g(p95), "met" if p95 <= MC_TARGET_RMS_P95 else "**missed**"),
              "",
              "Over the %d samples of each panel (percentiles interpolate linearly, as "
              "summary-stats.csv; the runs' status: %s; an incomplete run is one whose "
              "`t_end` came before `x_end`):" % (
                  mc["uneven"]["runs"], "; ".join(
                      "%s %s" % (s, ", ".join("%d %s" % (n, st) for st, n in
                                              sorted(mc[s]["statuses"].items())))
                      for s in SCENARIOS)),
              "",
              "| scenario | metric | mean | p5 | p50 | p95 | max |",
              "|---|---|---|---|---|---|---|"]
    for s in SCENARIOS:
        for k, name in MC_METRICS:
            st = mc[s]["stats"][k]
            lines.append("| %s | %s | %s | %s | %s | %s | %s |" % (
                s, name, *(g(st[n]) for n in ("mean", "p5", "p50", "p95", "max"))))
    lines += ["", "Which drawn errors the RMS follows: Spearman's rank correlation of the "
              "final-cure RMS deviation with each drawn model error (model against truth), "
              "signed / in magnitude (an error either way may hurt), and with the drawn G error "
              "(model G / true G - 1):", "",
              "| drawn error | " + " | ".join(SCENARIOS) + " |",
              "|---|" + "---|" * len(SCENARIOS)]
    for key in mc["uneven"]["draws"]:
        lines.append("| `%s` | %s |" % (key, " | ".join(
            pair(*rank_correlations(mc[s], key, resolved[s])) for s in SCENARIOS)))
    lines.append("| G error | %s |" % " | ".join(
        pair(spearman(mc[s]["g_error"], mc[s]["data"]["cure_rms_deviation"]),
             spearman(np.abs(mc[s]["g_error"]), mc[s]["data"]["cure_rms_deviation"]))
        for s in SCENARIOS))
    lines += ["", "![Monte Carlo: empirical CDF of the final-cure RMS per scenario, and the RMS "
              "against the drawn G error and against the draw it follows most, `%s`]"
              "(img/robustness-monte-carlo.png)" % strongest_draw(mc["uneven"],
                                                                  resolved["uneven"]),
              "", "The run files and the sweeps' summary.csv are in `%s`." % os.path.relpath(
                  out, root), ""]
    return "\n".join(lines)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--curesim", required=True)
    parser.add_argument("--root", required=True)
    parser.add_argument("--out", required=True)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--docs", help="where robustness.md and img/ go (default: ROOT/docs)")
    args = parser.parse_args()
    docs = args.docs or os.path.join(args.root, "docs")
    jobs = max(1, args.jobs)
    os.makedirs(os.path.join(args.out, "sweeps"), exist_ok=True)
    os.makedirs(os.path.join(docs, "img"), exist_ok=True)
    commit = git(args.root, "rev-parse", "--short", "HEAD") or "unknown"
    if git(args.root, "status", "--porcelain", "--untracked-files=no"):
        commit += " (with uncommitted changes)"
    sweeps = os.path.join(args.root, "scenarios", "sweeps")
    try:
        resolved = {s: resolve(args.curesim, os.path.join(args.root, "scenarios", s + ".yaml"))
                    for s in SCENARIOS}
        say("one at a time: 3 scenarios x 2 configurations")
        closed, cases = {}, {}
        for s in SCENARIOS:
            oat = os.path.join(sweeps, "model-error-oat-%s.yaml" % s)
            copy = g_estimated_copy(oat, os.path.join(args.out, "sweeps",
                                                      "model-error-oat-%s-g-estimated.yaml" % s))
            for config, sweep_file in (("defaults", oat), ("g-estimated", copy)):
                rows = sweep(args.curesim, sweep_file,
                             os.path.join(args.out, "oat-%s-%s" % (s, config)), jobs)
                columns = list(rows[0].keys())
                if config == "g-estimated":
                    check_g_estimated(rows, sweep_file)
                these = [dict(zip(("key", "value"), model_case(r, columns)), id=r["run_id"])
                         for r in rows]
                if s in cases and cases[s] != these:
                    raise RunError("%s: its cases differ from %s's" % (sweep_file, oat))
                if these[0]["key"] is not None:
                    raise RunError("%s: the first case must be the exact model, {}" % oat)
                cases[s] = these
                closed[(config, s)] = {r["run_id"]: r for r in rows}
        say("open loop tuned on the model")
        open_loop = open_loop_baseline(args.curesim, args.root, args.out, jobs, cases)
        say("joint Monte Carlo")
        mc = {}
        for s in SCENARIOS:
            sweep_file = os.path.join(sweeps, "model-error-monte-carlo-%s.yaml" % s)
            mc_dir = os.path.join(args.out, "monte-carlo-%s" % s)
            rows = sweep(args.curesim, sweep_file, mc_dir, jobs)
            check_g_estimated(rows, sweep_file)
            mc[s] = mc_analysis(rows, read_csv(os.path.join(mc_dir, "summary-stats.csv")),
                                resolved[s], sweep_file)
    except RunError as e:
        print("robustness-study: %s" % e, file=sys.stderr)
        return 1
    plot(mc, resolved, os.path.join(docs, "img", "robustness-monte-carlo.png"))
    wall = time.monotonic() - START
    cpu = sum(getattr(resource.getrusage(who), field) for who in (resource.RUSAGE_SELF,
                                                                  resource.RUSAGE_CHILDREN)
              for field in ("ru_utime", "ru_stime"))
    text = document(args.root, jobs, os.path.dirname(os.path.dirname(args.curesim)), args.out,
                    cases, closed, open_loop, mc, resolved, wall, cpu, commit)
    with open(os.path.join(docs, "robustness.md"), "w") as f:
        f.write(text)
    say("wrote %s and %s (%d curesim runs)" % (
        os.path.join(docs, "robustness.md"),
        os.path.join(docs, "img", "robustness-monte-carlo.png"), RUNS.runs))
    return 0


if __name__ == "__main__":
    sys.exit(main())
