#!/usr/bin/python3
"""Check that a curesim run file has the layout of docs/interfaces.md ("Output file (HDF5)").

Usage: /usr/bin/python3 scripts/check_layout.py RUN.h5

Verifies with h5py that every dataset of the layout exists with its shape, type and a `units`
attribute, that /time and /x are dimension scales attached to every other dataset (time first),
that the root attributes, /metrics and /input/scenario are there; then that xarray (engine
h5netcdf) opens every group with the dimensions named ('time', 'x'). Prints one line per problem
and exits 1 if there is any, 2 if the file cannot be read at all, 0 otherwise.
"""

import sys

import h5py
import numpy as np
import xarray as xr

# path -> (dimension names, units, kind); kind "f" float64, "i" int32.
LAYOUT = {
    "/x": (("x",), "m", "f"),
    "/time": (("time",), "s", "f"),
    "/plant/cure": (("time", "x"), "1", "f"),
    "/plant/temperature": (("time", "x"), "K", "f"),
    "/plant/absorption": (("x",), "1", "f"),
    "/sensor/temperature": (("time", "x"), "K", "f"),
    "/estimate/cure": (("time", "x"), "1", "f"),
    "/estimate/absorption": (("time", "x"), "1", "f"),
    "/estimate/cure_std": (("time", "x"), "1", "f"),
    "/estimate/absorption_std": (("time", "x"), "1", "f"),
    "/actuator/position": (("time",), "m", "f"),
    "/actuator/velocity": (("time",), "m/s", "f"),
    "/actuator/power": (("time",), "W", "f"),
    "/controller/solve_time": (("time",), "s", "f"),
    "/controller/status": (("time",), "1", "i"),
    "/controller/iterations": (("time",), "1", "i"),
    "/controller/cost": (("time",), "1", "f"),
}
ROOT_STRING_ATTRIBUTES = ["software", "software_version", "git_commit", "created", "host",
                          "command_line", "status"]
XARRAY_GROUPS = ["plant", "sensor", "estimate", "actuator", "controller"]


def is_vlen_utf8(h5type):
    info = h5py.check_string_dtype(h5type.dtype)
    return info is not None and info.length is None and info.encoding == "utf-8"


def check_units(obj, path, expected, problems):
    if "units" not in obj.attrs:
        problems.append(f"{path}: no `units` attribute")
        return
    if not is_vlen_utf8(obj.attrs.get_id("units")):
        problems.append(f"{path}: `units` is not a variable-length UTF-8 string")
    units = obj.attrs["units"]
    units = units.decode() if isinstance(units, bytes) else str(units)
    if expected is not None and units != expected:
        problems.append(f"{path}: units = {units!r}, expected {expected!r}")


def check_h5py(f, problems):
    sizes = {}
    for scale in ("/x", "/time"):
        if scale in f and isinstance(f[scale], h5py.Dataset) and f[scale].ndim == 1:
            sizes[scale[1:]] = f[scale].shape[0]
    for path, (dims, units, kind) in LAYOUT.items():
        if path not in f or not isinstance(f[path], h5py.Dataset):
            problems.append(f"{path}: missing dataset")
            continue
        ds = f[path]
        check_units(ds, path, units, problems)
        expected_shape = tuple(sizes.get(d, -1) for d in dims)
        if ds.shape != expected_shape:
            problems.append(f"{path}: shape {ds.shape}, expected {expected_shape} for {dims}")
        if kind == "f" and ds.dtype != np.float64:
            problems.append(f"{path}: dtype {ds.dtype}, expected float64")
        if kind == "i" and ds.dtype != np.int32:
            problems.append(f"{path}: dtype {ds.dtype}, expected int32")
        if path in ("/x", "/time"):
            if not h5py.h5ds.is_scale(ds.id):
                problems.append(f"{path}: not a dimension scale")
            continue
        for axis, name in enumerate(dims):
            scale = f.get("/" + name)
            if (not isinstance(scale, h5py.Dataset)
                    or not h5py.h5ds.is_attached(ds.id, scale.id, axis)):
                problems.append(f"{path}: /{name} not attached as scale of dimension {axis}")

    # Every dataset in the file, including ones beyond the table, carries units.
    def visit(name, obj):
        if isinstance(obj, h5py.Dataset) and "/" + name not in LAYOUT:
            check_units(obj, "/" + name, None, problems)
    f.visititems(visit)

    if "/input/scenario" not in f:
        problems.append("/input/scenario: missing dataset")
    else:
        ds = f["/input/scenario"]
        if ds.shape != () or not is_vlen_utf8(ds.id.get_type()):
            problems.append("/input/scenario: not a scalar variable-length UTF-8 string")

    if "/metrics" not in f or not isinstance(f["/metrics"], h5py.Group):
        problems.append("/metrics: missing group")
    else:
        for name, value in f["/metrics"].attrs.items():
            if not (np.isscalar(value) and np.issubdtype(np.asarray(value).dtype, np.floating)):
                problems.append(f"/metrics: attribute {name!r} is not a double")

    for name in ROOT_STRING_ATTRIBUTES:
        if name not in f.attrs:
            problems.append(f"/: missing attribute {name!r}")
        elif not is_vlen_utf8(f.attrs.get_id(name)):
            problems.append(f"/: attribute {name!r} is not a variable-length UTF-8 string")
    if "seed" not in f.attrs:
        problems.append("/: missing attribute 'seed'")
    elif np.asarray(f.attrs["seed"]).dtype != np.int64:
        problems.append("/: attribute 'seed' is not int64")


def check_xarray(path, problems):
    for group in XARRAY_GROUPS:
        try:
            with xr.open_dataset(path, group=group, engine="h5netcdf") as ds:
                if not ds.data_vars:
                    problems.append(f"xarray group {group!r}: no variables")
                for name, var in ds.data_vars.items():
                    dims = LAYOUT.get(f"/{group}/{name}", (None,))[0]
                    if dims is None or var.dims != dims:
                        problems.append(f"xarray /{group}/{name}: dims {var.dims}, expected {dims}")
        except Exception as e:  # noqa: BLE001 -- report any reader failure as a layout problem
            problems.append(f"xarray group {group!r}: cannot open: {type(e).__name__}: {e}")


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    path = argv[1]
    problems = []
    try:
        with h5py.File(path, "r") as f:
            check_h5py(f, problems)
            summary = {name: f[name].shape for name in ("/time", "/x") if name in f}
    except OSError as e:
        print(f"check_layout: {path}: cannot open: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # noqa: BLE001 -- a malformed file must not end in a traceback
        print(f"check_layout: {path}: cannot check: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    check_xarray(path, problems)
    for problem in problems:
        print(f"check_layout: {path}: {problem}", file=sys.stderr)
    if problems:
        print(f"check_layout: {path}: {len(problems)} problem(s)", file=sys.stderr)
        return 1
    k = summary.get("/time", ("?",))[0]
    n = summary.get("/x", ("?",))[0]
    print(f"check_layout: {path}: OK ({len(LAYOUT)} datasets + /input/scenario, K={k}, N={n}; "
          f"xarray groups {', '.join(XARRAY_GROUPS)} have dims (time, x))")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
