#!/usr/bin/python3
"""Writes a particle run with VTK's own vtkEnSightWriter, as ParaView's "Save Data" does: one
vtkUnstructuredGrid of VTK_VERTEX cells per step (the particles shuffled anew every step) with
point data id (the true ID, as a float), velocity and radius (cell data BlockId puts every
cell in part 1), and the case file VTK writes for
the steps. Also writes truth.txt: one line "step id x y z" per particle per step, the positions
as the float32 values handed to VTK (printed exactly).

Usage: write_vtk_ensight.py OUT_DIR PARTICLES STEPS
"""
import os
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import numpy_to_vtk


def positions(ids, step):
    """Analytic positions of particles `ids` at `step`: a helix per particle."""
    phase = 0.37 * ids + 0.21 * step
    return np.stack([0.1 * np.cos(phase) + 0.001 * ids,
                     0.1 * np.sin(phase),
                     0.05 * step - 0.0002 * ids], axis=1).astype(np.float32)


def point_array(values, name):
    a = numpy_to_vtk(np.ascontiguousarray(values), deep=1)
    a.SetName(name)
    return a


def grid(ids, step):
    xyz = positions(ids, step)
    points = vtk.vtkPoints()
    points.SetData(point_array(xyz, "points"))
    g = vtk.vtkUnstructuredGrid()
    g.SetPoints(points)
    for i in range(len(ids)):
        cell = vtk.vtkIdList()
        cell.InsertNextId(i)
        g.InsertNextCell(vtk.VTK_VERTEX, cell)
    # The part each cell goes to; without it the writer complains once per cell.
    g.GetCellData().AddArray(point_array(np.ones(len(ids), dtype=np.int32), "BlockId"))
    g.GetPointData().AddArray(point_array(ids.astype(np.float32), "id"))
    velocity = np.stack([np.zeros(len(ids)), np.ones(len(ids)), 0.5 * ids], axis=1)
    g.GetPointData().AddArray(point_array(velocity.astype(np.float32), "velocity"))
    g.GetPointData().AddArray(point_array((0.001 * (1 + ids % 3)).astype(np.float32), "radius"))
    return g, xyz


def main():
    out, count, steps = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    os.makedirs(out, exist_ok=True)
    rng = np.random.default_rng(7)
    writer = vtk.vtkEnSightWriter()
    writer.SetPath(out)
    writer.SetBaseName("vtkrun")
    writer.SetTransientGeometry(True)
    with open(os.path.join(out, "truth.txt"), "w") as truth:
        for step in range(steps):
            ids = rng.permutation(count) + 1
            g, xyz = grid(ids, step)
            writer.SetInputData(g)
            writer.SetTimeStep(step)
            writer.Write()
            for i, p in zip(ids, xyz):
                truth.write(f"{step} {i} {p[0]:.9g} {p[1]:.9g} {p[2]:.9g}\n")
    writer.WriteCaseFile(steps)


if __name__ == "__main__":
    main()
