#!/usr/bin/env python3
"""Check a .vtu file with meshio, a VTK reader independent of the vtkio crate tanah writes with.

Usage:
    python3 tests/vtk_independent_reader.py FILE.vtu [--expect-points N] [--fields a,b,c]
                                                     [--expect-json FILE.json]

Prints the number of points, the cells and every point-data and field-data array, then checks:
  * the file reads and its points are finite;
  * with --expect-points N: there are exactly N points;
  * with --fields a,b,c: each named point-data array exists and all its values are finite;
  * with --expect-json FILE.json: the points and the listed point-data arrays match the JSON
    document {"points": [[x,y,z],...], "fields": {"name": [values...]}, "time": t (optional)}
    within a relative tolerance of 1e-12 (scalars as lists of numbers, vectors and tensors as
    lists of 3- or 9-lists); "time" is compared with the TimeValue field data.

Exits 0 if every check passes, 1 if any fails (each failure is printed as "FAIL: ..."), and 2 on
bad usage. Needs `pip install meshio`.
"""

import argparse
import json
import sys

RTOL = 1e-12


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("file", help="the .vtu file to read")
    parser.add_argument("--expect-points", type=int, metavar="N", help="required point count")
    parser.add_argument(
        "--fields",
        default="",
        metavar="a,b,c",
        help="comma-separated point-data arrays that must exist with finite values",
    )
    parser.add_argument(
        "--expect-json", metavar="FILE.json", help="exact expected points and field values"
    )
    return parser.parse_args(argv)


def describe(name, array, np):
    array = np.asarray(array)
    text = f"  {name!r}: shape {array.shape}, dtype {array.dtype}"
    if array.size and np.issubdtype(array.dtype, np.number):
        text += f", min {array.min().item()!r}, max {array.max().item()!r}"
    return text


def compare(label, actual, expected, np, failures):
    """Compare arrays elementwise with a relative tolerance; record a failure if they differ."""
    actual = np.asarray(actual)
    try:
        expected = np.asarray(expected, dtype=np.float64)
    except (TypeError, ValueError) as err:
        failures.append(f"{label}: expected values in the JSON are not numeric ({err})")
        return
    if actual.ndim == 2 and actual.shape[1] == 1 and expected.ndim == 1:
        actual = actual[:, 0]  # meshio keeps NumberOfComponents="1" arrays as (n, 1)
    if actual.shape != expected.shape:
        failures.append(f"{label}: shape {actual.shape}, expected {expected.shape}")
        return
    close = np.isclose(actual.astype(np.float64), expected, rtol=RTOL, atol=0.0)
    if not close.all():
        bad = np.argwhere(~close)
        first = tuple(int(i) for i in bad[0])
        failures.append(
            f"{label}: {len(bad)} value(s) differ beyond rtol {RTOL}; first at index {first}: "
            f"{actual[first].item()!r} != {expected[first].item()!r}"
        )


def main(argv):
    args = parse_args(argv)
    try:
        import meshio
        import numpy as np
    except ImportError as err:
        print(f"FAIL: cannot import meshio/numpy ({err}); run `pip install meshio`")
        return 1

    try:
        # The format's own reader raises the real error; meshio.read() would print it and exit.
        mesh = meshio.vtu.read(args.file)
    except (Exception, SystemExit) as err:  # parse errors come in many exception types
        details = str(err) or "(no details)"
        print(f"FAIL: meshio cannot read {args.file}: {type(err).__name__}: {details}")
        return 1

    failures = []
    points = np.asarray(mesh.points)
    num_points = points.shape[0]
    print(f"file: {args.file}")
    print(f"points: {num_points}")
    for block in mesh.cells:
        print(f"cells: {len(block.data)} of type {block.type}")
    print("point data:")
    for name, array in mesh.point_data.items():
        print(describe(name, array, np))
    if mesh.field_data:
        print("field data:")
        for name, array in mesh.field_data.items():
            print(describe(name, array, np))

    if not np.isfinite(points).all():
        failures.append("points contain non-finite coordinates")
    if args.expect_points is not None and num_points != args.expect_points:
        failures.append(f"{num_points} points, expected {args.expect_points}")

    for name in filter(None, (f.strip() for f in args.fields.split(","))):
        if name not in mesh.point_data:
            failures.append(f"point-data array {name!r} is missing")
            continue
        array = np.asarray(mesh.point_data[name])
        if not np.issubdtype(array.dtype, np.number) or not np.isfinite(array).all():
            failures.append(f"point-data array {name!r} has non-finite values")
        if array.shape[0] != num_points:
            failures.append(f"point-data array {name!r} has {array.shape[0]} tuples")

    if args.expect_json:
        try:
            with open(args.expect_json, encoding="utf-8") as f:
                expected = json.load(f)
        except (OSError, ValueError) as err:
            print(f"FAIL: cannot read {args.expect_json}: {err}")
            return 1
        if "points" in expected:
            compare("points", points, expected["points"], np, failures)
        for name, values in expected.get("fields", {}).items():
            if name not in mesh.point_data:
                failures.append(f"point-data array {name!r} from the JSON is missing")
            else:
                compare(f"point-data array {name!r}", mesh.point_data[name], values, np, failures)
        if "time" in expected:
            if "TimeValue" not in mesh.field_data:
                failures.append("no TimeValue field data, but the JSON gives a time")
            else:
                time = np.asarray(mesh.field_data["TimeValue"]).reshape(-1)
                compare("TimeValue", time[:1], [expected["time"]], np, failures)

    for failure in failures:
        print(f"FAIL: {failure}")
    if failures:
        return 1
    print("OK")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
