#!/usr/bin/python3
"""`granary isosurface` against VTK on the same field: usage
isosurface_vtk_bench.py GRID.vdb FIELD VALUE [--granary PATH] [--repeat N].

Ours: the command in a fresh process, --json (its meshing time, OpenVDB's volumeToMesh, and its
whole run: read, mesh, write the .vtp). VTK: the grid read with pyopenvdb into a dense
vtkImageData over its active bounding box (inactive voxels 0, as our background), then
vtkFlyingEdges3D and vtkContourFilter at the same value, timing Update() alone. Prints one table
with the ratios (best of N runs each). VTK's filters run on its SMP backend (TBB in Debian's VTK).
"""
import argparse
import json
import os
import subprocess
import tempfile
import time

import numpy as np
import pyopenvdb
import vtk
from vtk.util.numpy_support import numpy_to_vtk, vtk_to_numpy

HERE = os.path.dirname(os.path.abspath(__file__))


def dense_image(path, field):
    grid = pyopenvdb.read(path, field)
    (i0, j0, k0), (i1, j1, k1) = grid.evalActiveVoxelBoundingBox()
    # One voxel of background around the active box, so that surfaces close as ours do.
    lo = (i0 - 1, j0 - 1, k0 - 1)
    shape = (i1 - i0 + 3, j1 - j0 + 3, k1 - k0 + 3)
    dense = np.zeros(shape, dtype=np.float32)
    grid.copyToArray(dense, ijk=lo)
    h = grid.transform.voxelSize()[0]
    image = vtk.vtkImageData()
    image.SetDimensions(*shape)
    image.SetSpacing(h, h, h)
    image.SetOrigin(lo[0] * h, lo[1] * h, lo[2] * h)
    # vtkImageData is x-fastest; the numpy array is (i, j, k) with k fastest.
    scalars = numpy_to_vtk(np.ascontiguousarray(dense.transpose(2, 1, 0)).ravel(), deep=True)
    scalars.SetName(field)
    image.GetPointData().SetScalars(scalars)
    return image, grid.activeVoxelCount()


def area(poly):
    mass = vtk.vtkMassProperties()
    tri = vtk.vtkTriangleFilter()
    tri.SetInputData(poly)
    mass.SetInputConnection(tri.GetOutputPort())
    mass.Update()
    return mass.GetSurfaceArea()


def run_vtk(image, value, make, repeat):
    best = float("inf")
    out = None
    for _ in range(repeat):
        f = make()
        f.SetInputData(image)
        f.SetValue(0, value)
        start = time.perf_counter()
        f.Update()
        best = min(best, time.perf_counter() - start)
        out = f.GetOutput()
    return best, out.GetNumberOfPolys(), area(out)


def run_ours(granary, path, field, value, repeat):
    best = None
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "surface.vtp")
        for _ in range(repeat):
            start = time.perf_counter()
            text = subprocess.run([granary, "isosurface", path, "--field", field, "--value",
                                   str(value), "-o", out, "--json"], check=True,
                                  capture_output=True, text=True).stdout
            process = time.perf_counter() - start
            s = json.loads(text)
            s["process_seconds"] = process
            if best is None or s["mesh_seconds"] < best["mesh_seconds"]:
                best = s
    return best


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("vdb")
    p.add_argument("field")
    p.add_argument("value", type=float)
    p.add_argument("--granary", default=os.path.join(HERE, "..", "build", "release", "tools",
                                                     "granary", "granary"))
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args()
    ours = run_ours(a.granary, a.vdb, a.field, a.value, a.repeat)
    image, active = dense_image(a.vdb, a.field)
    dims = image.GetDimensions()
    fe = run_vtk(image, a.value, vtk.vtkFlyingEdges3D, a.repeat)
    cf = run_vtk(image, a.value, vtk.vtkContourFilter, a.repeat)
    print("%s '%s' = %g: %d active voxels, dense box %dx%dx%d = %d points (VTK SMP: %s)"
          % (a.vdb, a.field, a.value, active, dims[0], dims[1], dims[2],
             dims[0] * dims[1] * dims[2], vtk.vtkSMPTools().GetBackend()))
    print("%-38s %10s %10s %10s %8s" % ("", "seconds", "triangles", "area", "ratio"))
    m = ours["mesh_seconds"]
    print("%-38s %10.4f %10d %10.5f %8s" % ("granary isosurface: volumeToMesh", m,
                                            ours["triangles"], ours["area"], "1.00"))
    print("%-38s %10.4f %10s %10s %8s" % ("granary isosurface: whole command", ours["seconds"],
                                          "", "", ""))
    print("%-38s %10.4f %10s %10s %8s" % ("granary isosurface: fresh process",
                                          ours["process_seconds"], "", "", ""))
    for name, (t, tris, ar) in (("VTK vtkFlyingEdges3D (dense)", fe),
                                ("VTK vtkContourFilter (dense)", cf)):
        print("%-38s %10.4f %10d %10.5f %8.2f" % (name, t, tris, ar, t / m))


if __name__ == "__main__":
    main()
