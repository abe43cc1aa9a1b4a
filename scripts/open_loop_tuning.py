"""The open-loop scan a line would run, tuned by bisection on a nominal panel: shared by
scripts/compare_controllers.py (tuned on the truth) and scripts/robustness_study.py (tuned on the
model the engineer believes).

The scan runs at `actuator.velocity_max` with the power whose scan of a nominal panel
(`target.absorption=1.0`, `estimator.type=perfect`) ends with a mean final cure
(`/metrics@cure_mean`) at the set point, found by bisection on [0, power_max] (as
NominalOpenLoopPower() in tests/runner/closed_loop_dekf_test.cpp). When even power_max falls short
at full speed, the power is power_max and the velocity is bisected instead (the line slows down).
Needs Debian's python3-h5py and python3-yaml.
"""
import os
import subprocess

try:
    import h5py
    import yaml
except ImportError:
    import system_python  # the interpreter on PATH lacks Debian's packages: use /usr/bin/python3
    system_python.reexec_if_not_system()
    raise

ITERATIONS = 30          # bisection steps, as the test (300 W / 2^30 is below the 1e-6 printed)
NOMINAL = ["target.absorption=1.0", "estimator.type=perfect"]


class RunError(RuntimeError):
    pass


class UnreachableSetpoint(RunError):
    """No open-loop scan within t_end reaches the set point; runs: the tuning runs it took."""

    def __init__(self, message, runs):
        super().__init__(message)
        self.runs = runs


def num(value):
    """A number as --set takes it: six decimals, like std::to_string in the test."""
    return "%f" % value


def text(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def run(curesim, scenario, out, sets, read=None):
    """`curesim run SCENARIO -o OUT --set S...`; its metrics, status, resolved scenario and git
    commit, plus read(file) when given. A non-zero exit raises RunError with curesim's message."""
    cmd = [curesim, "run", scenario, "-o", out, "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        raise RunError("%s\n  exit %d: %s" % (" ".join(cmd), proc.returncode,
                                               proc.stderr.strip() or proc.stdout.strip()))
    with h5py.File(out, "r") as f:
        result = {"metrics": {k: float(v) for k, v in f["metrics"].attrs.items()},
                  "status": text(f.attrs["status"]),
                  "scenario": yaml.safe_load(text(f["input/scenario"][()])),
                  "commit": text(f.attrs.get("git_commit", b"")),
                  "path": out, "sets": sets}
        if read is not None:
            result.update(read(f, result))
    return result


def resolve(curesim, scenario, sets=()):
    """The scenario with every key resolved (`curesim check`), with the --set overrides sets."""
    cmd = [curesim, "check", scenario]
    for s in sets:
        cmd += ["--set", s]
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        raise RunError("%s\n  exit %d: %s" % (" ".join(cmd), proc.returncode,
                                               proc.stderr.strip()))
    return yaml.safe_load(proc.stdout)


def bisect(evaluate, lo, hi, increasing):
    """The x in [lo, hi] where evaluate(x) crosses the set point; evaluate returns cure - set point.
    increasing: the cure grows with x (power) or falls with it (velocity)."""
    for _ in range(ITERATIONS):
        mid = 0.5 * (lo + hi)
        below = evaluate(mid) < 0.0
        if below == increasing:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def tune_open_loop(curesim, scenario, resolved, tmpdir, name, sets=()):
    """The open-loop scan (velocity, power, how, tuning runs) tuned on the nominal panel of
    scenario with the --set overrides sets (resolved: that scenario from resolve()). The tuning
    runs write tmpdir/<name>-tune.h5, so concurrent tunings need distinct names."""
    setpoint = resolved["setpoint"]["cure"]
    p_max = resolved["source"]["power_max"]
    v_max = resolved["actuator"]["velocity_max"]
    cache = {}

    def nominal(velocity, power):
        key = (num(velocity), num(power))
        if key not in cache:
            run_sets = list(sets) + NOMINAL + ["controller.type=open_loop",
                                               "controller.velocity=" + key[0],
                                               "controller.power=" + key[1]]
            cache[key] = run(curesim, scenario, os.path.join(tmpdir, name + "-tune.h5"), run_sets)
        return cache[key]

    full = nominal(v_max, p_max)
    if full["metrics"]["cure_mean"] >= setpoint:
        power = bisect(lambda p: nominal(v_max, p)["metrics"]["cure_mean"] - setpoint,
                       0.0, p_max, increasing=True)
        return v_max, power, "power bisected at velocity_max", len(cache)
    # Full power at full speed falls short of the set point: the line must slow down. Bisect the
    # velocity at power_max, from a speed that still finishes the scan well within t_end.
    span = resolved["actuator"]["x_end"] - resolved["actuator"]["x_start"]
    v_lo = max(resolved["actuator"]["velocity_min"], 1.1 * span / resolved["time"]["t_end"])
    slow = nominal(v_lo, p_max)
    if slow["status"] != "complete" or slow["metrics"]["cure_mean"] < setpoint:
        raise UnreachableSetpoint(
            "%s: no open-loop scan reaches the set point %g on the nominal panel "
            "(power_max at %g m/s: cure_mean %g, status %s)"
            % (name, setpoint, v_lo, slow["metrics"]["cure_mean"], slow["status"]), len(cache))
    velocity = bisect(lambda v: nominal(v, p_max)["metrics"]["cure_mean"] - setpoint,
                      v_lo, v_max, increasing=False)
    return velocity, p_max, ("power_max reaches only cure_mean %.4f at velocity_max: "
                             "velocity bisected at power_max" % full["metrics"]["cure_mean"]), \
        len(cache)
