"""Reads a `granary grid` .vdb with pyopenvdb (OpenVDB's own Python module) and the particles of
the same step from a .vtp written by `granary export` with VTK, and recomputes the fields by
the definition at random active voxels with numpy: the independent check of our files.

usage: grid_vdb_check.py GRID.vdb PARTICLES.vtp (--density RHO | --mass NAME)
                         [--radius NAME] [--velocity NAME]
Also checks that the grid's integrals of solid fraction and density equal the particles' volume
and mass within 0.1 % (the file must cover every particle's kernel: no --box).
Exits non-zero with a message on the first mismatch; prints a JSON summary when all agree."""
import argparse
import json
import math
import sys

import numpy as np
import pyopenvdb as vdb
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def fail(message):
    sys.exit(f"grid_vdb_check: {message}")


def read_particles(args):
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(args.particles)
    reader.Update()
    poly = reader.GetOutput()
    # A .vtp of one step from granary export: the particles' points with their attributes.
    x = vtk_to_numpy(poly.GetPoints().GetData()).astype(np.float64)
    data = poly.GetPointData()

    def column(name):
        array = data.GetArray(name)
        if array is None:
            fail(f"{args.particles} has no point array {name}")
        return vtk_to_numpy(array).astype(np.float64)

    r = column(args.radius)
    v = column(args.velocity)
    m = column(args.mass) if args.mass else args.density * 4.0 / 3.0 * math.pi * r ** 3
    return x, r, v, m


def check_integrals(by_name, h, r, m):
    """∫ν dV = Σ V and ∫ρ dV = Σ m over every voxel of the file."""
    for name, want in (("solid_fraction", (4 / 3 * math.pi * r ** 3).sum()),
                       ("density", m.sum())):
        total = sum(item.value for item in by_name[name].citerOnValues()) * h ** 3
        if abs(total - want) > 1e-3 * want:
            fail(f"integral of {name} {total} against the particles' {want}")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("grid")
    parser.add_argument("particles")
    parser.add_argument("--density", type=float, default=2500.0)
    parser.add_argument("--mass")
    parser.add_argument("--radius", default="radius")
    parser.add_argument("--velocity", default="velocity")
    args = parser.parse_args()
    grids, meta = vdb.readAll(args.grid)
    by_name = {g.name: g for g in grids}
    for name in ("solid_fraction", "density", "velocity", "granular_temperature"):
        if name not in by_name:
            fail(f"no grid {name}; the file has {sorted(by_name)}")
    for key in ("time", "step", "kernel", "width", "cutoff", "source", "granary_version"):
        if key not in meta:
            fail(f"file metadata has no '{key}': {sorted(meta)}")
    if meta["kernel"] != "gaussian":
        fail(f"kernel {meta['kernel']}")
    velocity = by_name["velocity"]
    if velocity.valueTypeName != "vec3s" or velocity.vectorType == "invariant":
        fail(f"velocity is {velocity.valueTypeName}, vector type {velocity.vectorType}")
    h = velocity.transform.voxelSize()[0]
    if abs(velocity.transform.indexToWorld((3, -2, 5))[0] - 3 * h) > 1e-12:
        fail("voxel centres are not at index × H")
    w, c = meta["width"], meta["cutoff"]
    z = (2 * math.pi * w * w) ** 1.5 * (math.erf(c / math.sqrt(2))
                                        - math.sqrt(2 / math.pi) * c * math.exp(-c * c / 2))
    x, r, v, m = read_particles(args)
    if meta["width"] >= 0.5 * h:
        check_integrals(by_name, h, r, m)
    nu_acc = by_name["solid_fraction"].getConstAccessor()
    rho_acc = by_name["density"].getConstAccessor()
    u_acc = velocity.getConstAccessor()
    t_acc = by_name["granular_temperature"].getConstAccessor()
    rng = np.random.default_rng(5)
    voxels = [item.min for item in by_name["solid_fraction"].citerOnValues()]
    if len(voxels) != by_name["solid_fraction"].activeVoxelCount():
        fail("active tiles where voxels were expected")
    worst = 0.0
    for k in rng.choice(len(voxels), size=min(150, len(voxels)), replace=False):
        ijk = voxels[k]
        centre = np.array(ijk, dtype=np.float64) * h
        d2 = ((x - centre) ** 2).sum(axis=1)
        inside = d2 < (c * w) ** 2
        if not inside.any():
            fail(f"voxel {ijk} is active without a particle within the cut-off")
        phi = np.where(inside, np.exp(-d2 / (2 * w * w)) / z, 0.0)
        rho = (m * phi).sum()
        u = (m[:, None] * v * phi[:, None]).sum(axis=0) / rho
        temp = (m * ((v - u) ** 2).sum(axis=1) * phi).sum() / (3 * rho)
        expected = {
            "solid_fraction": (nu_acc.getValue(ijk), (4 / 3 * math.pi * r ** 3 * phi).sum()),
            "density": (rho_acc.getValue(ijk), rho),
            "granular_temperature": (t_acc.getValue(ijk), temp),
        }
        got_u = np.array(u_acc.getValue(ijk))
        expected["velocity"] = (float(np.abs(got_u - u).max()) + np.abs(u).max(), np.abs(u).max())
        scale = {"granular_temperature": 1e-6 * float((u ** 2).sum()) + 1e-12,
                 "velocity": 1e-6}
        for name, (got, want) in expected.items():
            err = abs(got - want) / max(abs(want), scale.get(name, 0.0))
            worst = max(worst, err)
            if err > 2e-5:
                fail(f"{name} at {ijk}: file {got}, numpy {want}")
    print(json.dumps({"voxels_checked": min(150, len(voxels)), "worst_relative": worst,
                      "active": len(voxels)}))


main()
