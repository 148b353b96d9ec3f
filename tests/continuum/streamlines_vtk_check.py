"""Reads a streamlines .vtp of a rigid rotation with VTK's own XML reader and checks it against
the analytic field v = omega z x (p - c): the arrays vtkStreamTracer writes (names, types,
components), one line per seed and direction, each at constant radius with the analytic velocity
and speed at every point, time consistent with the arc length, the lines that come round closing
on their seed, and a sampled linear grid (1 + x + 2y) exact at every point.

    streamlines_vtk_check.py FILE.vtp --omega W --center CX,CY --seeds N
        [--direction forward|backward|both] [--density NAME] [--vector NAME]
Exits 1 naming the first failed check; prints the worst closure error found.
"""
import argparse
import math
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def fail(message):
    print("streamlines_vtk_check: " + message)
    sys.exit(1)


def read(path):
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(path)
    reader.Update()
    data = reader.GetOutput()
    if data is None or data.GetNumberOfPoints() == 0:
        fail(f"VTK read no points from {path}")
    return data


def array(attributes, name, vtk_type, components):
    a = attributes.GetArray(name)
    if a is None:
        fail(f"no array '{name}'")
    if a.GetDataType() != vtk_type or a.GetNumberOfComponents() != components:
        fail(f"array '{name}' is {a.GetDataTypeAsString()} x {a.GetNumberOfComponents()}")
    return vtk_to_numpy(a)


def lines_of(data):
    cells = data.GetLines()
    offsets = vtk_to_numpy(cells.GetOffsetsArray())
    connectivity = vtk_to_numpy(cells.GetConnectivityArray())
    return [connectivity[offsets[i]:offsets[i + 1]] for i in range(len(offsets) - 1)]


def closure(xy, centre):
    """Distance from the seed to where the line first comes round to its half-plane, or None."""
    rel = xy - centre
    a = np.arctan2(rel[:, 1], rel[:, 0])
    u = np.remainder(a - a[0] + math.pi, 2 * math.pi) - math.pi
    for i in range(1, len(u) - 1):
        if u[i] < 0 <= u[i + 1] and u[i + 1] - u[i] < 1:
            t = -u[i] / (u[i + 1] - u[i])
            p = xy[i] + t * (xy[i + 1] - xy[i])
            return float(np.linalg.norm(p - xy[0]))
    return None


def check_line(k, ids, points, pd, args, centre):
    p = points[ids]
    r = np.linalg.norm(p[:, :2] - centre, axis=1)
    if np.max(np.abs(r - r[0])) > 1e-3 * r[0]:
        fail(f"line {k}: radius varies by {np.max(np.abs(r - r[0]))} of {r[0]}")
    v = pd["vector"][ids]
    expected = np.column_stack([-args.omega * (p[:, 1] - centre[1]),
                                args.omega * (p[:, 0] - centre[0]), np.zeros(len(p))])
    scale = args.omega * r[0]
    if np.max(np.abs(v - expected)) > 1e-4 * scale:
        fail(f"line {k}: velocity off the analytic field by {np.max(np.abs(v - expected))}")
    if np.max(np.abs(pd["speed"][ids] - np.linalg.norm(v, axis=1))) > 1e-5 * scale:
        fail(f"line {k}: speed is not |{args.vector}|")
    t = pd["time"][ids]
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    if t[0] != 0 or np.max(np.abs(np.abs(t) * scale - arc)) > 1e-3 * max(arc[-1], 1e-9):
        fail(f"line {k}: IntegrationTime x speed differs from the arc length")
    if "density" in pd:
        d = pd["density"][ids]
        if np.max(np.abs(d - (1 + p[:, 0] + 2 * p[:, 1]))) > 1e-4 * (1 + 3 * np.max(np.abs(p))):
            fail(f"line {k}: the sampled grid differs from 1 + x + 2y")
    return t, closure(p[:, :2], centre), r[0]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("vtp")
    ap.add_argument("--omega", type=float, required=True)
    ap.add_argument("--center", required=True)
    ap.add_argument("--seeds", type=int, required=True)
    ap.add_argument("--direction", default="both")
    ap.add_argument("--density")
    ap.add_argument("--vector", default="velocity")
    args = ap.parse_args()
    centre = np.array([float(x) for x in args.center.split(",")])
    data = read(args.vtp)
    points = vtk_to_numpy(data.GetPoints().GetData()).astype(np.float64)
    point_data = data.GetPointData()
    pd = {"vector": array(point_data, args.vector, vtk.VTK_FLOAT, 3),
          "speed": array(point_data, "speed", vtk.VTK_FLOAT, 1),
          "time": array(point_data, "IntegrationTime", vtk.VTK_DOUBLE, 1)}
    if args.density:
        pd["density"] = array(point_data, args.density, vtk.VTK_FLOAT, 1)
    reasons = array(data.GetCellData(), "ReasonForTermination", vtk.VTK_INT, 1)
    seed_ids = array(data.GetCellData(), "SeedIds", vtk.VTK_INT, 1)
    per_seed = 2 if args.direction == "both" else 1
    lines = lines_of(data)
    if len(lines) != per_seed * args.seeds:
        fail(f"{len(lines)} lines for {args.seeds} seeds, direction {args.direction}")
    if list(seed_ids) != list(range(args.seeds)) * per_seed:  # as vtkStreamTracer orders them
        fail(f"SeedIds {list(seed_ids)}")
    if not all(reason in (1, 4, 5, 6) for reason in reasons):
        fail(f"ReasonForTermination {list(reasons)}")
    worst = 0.0
    for k, ids in enumerate(lines):
        t, closed, radius = check_line(k, ids, points, pd, args, centre)
        backward = args.direction == "backward" or (per_seed == 2 and k >= args.seeds)
        steps = np.diff(t)
        if (backward and np.any(steps >= 0)) or (not backward and np.any(steps <= 0)):
            fail(f"line {k}: IntegrationTime does not run {'down' if backward else 'up'}")
        if closed is not None:
            worst = max(worst, closed / radius)
            if closed > 1e-3 * radius:
                fail(f"line {k}: comes round {closed} from its seed (radius {radius})")
    print(f"streamlines_vtk_check: {len(lines)} lines, {len(points)} points; worst closure "
          f"{worst:.3g} of the radius")


main()
