#!/usr/bin/python3
"""Reads an iso-surface .vtp with VTK's own vtkXMLPolyDataReader and checks it against the sphere
it should be: usage isosurface_vtk_check.py FILE.vtp CX CY CZ RADIUS TOLERANCE POINTS TRIANGLES.

VTK must read it without an error or warning, see POINTS points and TRIANGLES cells, every cell a
triangle, every point within TOLERANCE of the sphere, and a three-component "Normals" point array
of unit vectors pointing out of the sphere. Prints nothing and exits 0 on success; prints what
failed and exits 1 otherwise.
"""
import os
import sys

try:
    import numpy as np
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
except ImportError:
    # A `python3` first on PATH may lack Debian's numpy and VTK: run under the system one.
    if os.path.exists("/usr/bin/python3") and sys.executable != "/usr/bin/python3":
        os.execv("/usr/bin/python3", ["/usr/bin/python3"] + sys.argv)
    raise


def read(path, messages):
    reader = vtk.vtkXMLPolyDataReader()
    for event in ("ErrorEvent", "WarningEvent"):
        reader.AddObserver(event, lambda caller, ev: messages.append("VTK reports an " + ev))
    if not reader.CanReadFile(path):
        messages.append("vtkXMLPolyDataReader cannot read %s" % path)
        return None
    reader.SetFileName(path)
    reader.Update()
    return reader.GetOutput()


def check(poly, centre, radius, tolerance, points, triangles):
    errors = []
    if poly.GetNumberOfPoints() != points or poly.GetNumberOfPolys() != triangles:
        return ["VTK sees %d points, %d polygons; expected %d, %d"
                % (poly.GetNumberOfPoints(), poly.GetNumberOfPolys(), points, triangles)]
    sizes = np.diff(vtk_to_numpy(poly.GetPolys().GetOffsetsArray()))
    if np.any(sizes != 3):
        errors.append("%d polygons are not triangles" % np.count_nonzero(sizes != 3))
    xyz = vtk_to_numpy(poly.GetPoints().GetData()).astype(np.float64)
    r = np.linalg.norm(xyz - centre, axis=1)
    worst = np.max(np.abs(r - radius))
    if worst > tolerance:
        errors.append("a point is %g from the sphere (tolerance %g)" % (worst, tolerance))
    normals = poly.GetPointData().GetArray("Normals")
    if normals is None or normals.GetNumberOfComponents() != 3:
        return errors + ["no three-component Normals point array"]
    n = vtk_to_numpy(normals).astype(np.float64)
    if np.max(np.abs(np.linalg.norm(n, axis=1) - 1.0)) > 1e-5:
        errors.append("a normal is not of unit length")
    outward = np.einsum("ij,ij->i", n, (xyz - centre) / r[:, None])
    if np.min(outward) < 0.95:
        errors.append("a normal points %g along the outward radius" % np.min(outward))
    return errors


def main():
    path = sys.argv[1]
    centre = np.array([float(v) for v in sys.argv[2:5]])
    radius, tolerance = float(sys.argv[5]), float(sys.argv[6])
    points, triangles = int(sys.argv[7]), int(sys.argv[8])
    messages = []
    poly = read(path, messages)
    errors = messages if poly is None else messages + check(poly, centre, radius, tolerance,
                                                            points, triangles)
    for e in errors:
        print(e)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
