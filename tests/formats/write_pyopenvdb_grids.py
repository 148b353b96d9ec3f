"""Writes a .vdb with OpenVDB's own Python module (pyopenvdb), not with Granary, for
vdb_file_test: a float grid holding i + 2j + 3k at scattered voxels (negative indices too) and
an active tile of 2.5 that fill() makes, a Vec3s grid holding (i, j, k), a grid with a shifted
transform and a bool grid (both refused by Granary's reader), and file metadata.

usage: write_pyopenvdb_grids.py OUT.vdb"""
import sys

import pyopenvdb as vdb

VOXELS = [(0, 0, 0), (1, 2, 3), (-1, -2, -3), (7, 8, 9), (-9, 4, 17), (100, -50, 3)]


def linear(grid, scale):
    grid.transform = vdb.createLinearTransform(voxelSize=scale)
    return grid


def main():
    out = sys.argv[1]
    f = linear(vdb.FloatGrid(), 0.25)
    f.name = "linear"
    acc = f.getAccessor()
    for ijk in VOXELS:
        acc.setValueOn(ijk, float(ijk[0] + 2 * ijk[1] + 3 * ijk[2]))
    # A whole leaf-sized, leaf-aligned box of 2.5: OpenVDB stores it as one active tile.
    f.fill((-16, -16, -16), (-9, -9, -9), 2.5, True)
    v = linear(vdb.Vec3SGrid(), 0.25)
    v.name = "velocity"
    v.vectorType = "contravariant relative"
    vacc = v.getAccessor()
    for ijk in VOXELS:
        vacc.setValueOn(ijk, tuple(float(c) for c in ijk))
    shifted = vdb.FloatGrid()
    shifted.name = "shifted"
    shifted.transform = vdb.createLinearTransform(
        [[0.25, 0, 0, 0], [0, 0.25, 0, 0], [0, 0, 0.25, 0], [0.1, 0, 0, 1]])
    shifted.getAccessor().setValueOn((0, 0, 0), 1.0)
    flags = linear(vdb.BoolGrid(), 0.25)
    flags.name = "flags"
    flags.getAccessor().setValueOn((0, 0, 0), True)
    vdb.write(out, grids=[f, v, shifted, flags],
              metadata={"time": 1.5, "step": 7, "source": "pyopenvdb"})


main()
