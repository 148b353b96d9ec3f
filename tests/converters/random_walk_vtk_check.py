#!/usr/bin/python3
"""Checks bench/random_walk_ensight.py against VTK: writes a small run (2000 particles x 3
steps) in a temporary directory, reads it with VTK's vtkGenericEnSightReader and asserts that,
at every step, VTK sees N particles whose coordinates, radius and velocity equal (bit for bit)
the float32 arrays the writer returned, in file order. VTK's legacy Gold reader drops measured
ids, so the ids are checked on the writer's side only: every step holds 1..N once, and each id
keeps its radius across steps (the ids follow the particles through the shuffles).

Prints nothing and exits 0 on success; prints the mismatches and exits 1 otherwise.
"""
import os
import sys
import tempfile

try:
    import numpy as np
    import vtk
except ImportError:
    # A `python3` first on PATH (pyenv, a venv) may lack Debian's numpy and VTK bindings:
    # run again under the system interpreter that has python3-numpy and python3-vtk9.
    if os.path.exists("/usr/bin/python3") and sys.executable != "/usr/bin/python3":
        os.execv("/usr/bin/python3", ["/usr/bin/python3"] + sys.argv)
    raise

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "bench"))
from random_walk_ensight import write_run  # noqa: E402
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402

PARTICLES = 2000
STEPS = 3


def read_vtk_steps(case):
    """Per VTK time step: the measured block's points and point arrays, as numpy arrays."""
    reader = vtk.vtkGenericEnSightReader()
    reader.SetCaseFileName(case)
    reader.ReadAllVariablesOn()
    reader.UpdateInformation()
    times = reader.GetTimeSets().GetItem(0)
    steps = []
    for i in range(times.GetNumberOfTuples()):
        reader.UpdateTimeStep(times.GetValue(i))
        steps.append(measured_block(reader.GetOutput()))
    return [times.GetValue(i) for i in range(times.GetNumberOfTuples())], steps


def measured_block(output):
    """The particles' block: VTK reads measured data as polydata (the box: unstructured grid)."""
    for b in range(output.GetNumberOfBlocks()):
        block = output.GetBlock(b)
        if block is not None and block.IsA("vtkPolyData"):
            data = block.GetPointData()
            return {"points": vtk_to_numpy(block.GetPoints().GetData()).copy(),
                    "cells": block.GetNumberOfCells(),
                    "radius": vtk_to_numpy(data.GetArray("radius")).copy(),
                    "velocity": vtk_to_numpy(data.GetArray("velocity")).copy()}
    return None


def compare_step(step, seen, run, k):
    errors = []
    if seen is None:
        return ["step %d: VTK output has no measured (polydata) block" % step]
    if len(seen["points"]) != PARTICLES or seen["cells"] != PARTICLES:
        errors.append("step %d: VTK sees %d points, %d cells, expected %d"
                      % (step, len(seen["points"]), seen["cells"], PARTICLES))
        return errors
    for vtk_key, key in (("points", "positions"), ("radius", "radius"), ("velocity", "velocity")):
        expected = run[key][k]
        if seen[vtk_key].dtype != np.float32 or not np.array_equal(seen[vtk_key], expected):
            bad = np.count_nonzero(seen[vtk_key].reshape(expected.shape) != expected)
            errors.append("step %d: %s differs (%s, %d values differ)"
                          % (step, key, seen[vtk_key].dtype, bad))
    return errors


def check_ids(run):
    errors = []
    radius_by_id = None
    for k, step in enumerate(run["steps"]):
        ids = run["ids"][k]
        if not np.array_equal(np.sort(ids), np.arange(1, PARTICLES + 1)):
            errors.append("step %d: ids are not 1..%d once each" % (step, PARTICLES))
            continue
        by_id = np.empty(PARTICLES, dtype=np.float32)
        by_id[ids - 1] = run["radius"][k]
        if radius_by_id is not None and not np.array_equal(by_id, radius_by_id):
            errors.append("step %d: a particle's radius changed: ids do not follow" % step)
        radius_by_id = by_id
    if np.array_equal(run["ids"][0], run["ids"][-1]):
        errors.append("the file order was not shuffled between the first and last step")
    return errors


def main():
    with tempfile.TemporaryDirectory(prefix="random_walk_vtk_") as out:
        run = write_run(out, particles=PARTICLES, steps=STEPS, seed=7)
        times, seen = read_vtk_steps(run["case"])
    errors = check_ids(run)
    if not np.array_equal(np.float32(times), run["times"].astype(np.float32)):
        errors.append("VTK time values %s, expected %s" % (times, run["times"]))
    if len(seen) != STEPS:
        errors.append("VTK sees %d steps, expected %d" % (len(seen), STEPS))
    for k, step in enumerate(run["steps"][:len(seen)]):
        errors += compare_step(step, seen[step], run, k)
    for e in errors:
        print("random_walk_vtk_check: " + e, file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
