#pragma once
// The OpenVDB baseline of the grid benchmark: OpenVDB 10's own point rasterisation,
// points::rasterizeTrilinear (a weighted trilinear splat onto the 8 voxels around each point, the
// inverse of trilinear interpolation; not a Gaussian), of a PointDataGrid made with
// points::createPointDataGrid. OpenVDB stays inside grid_openvdb_baseline.cpp.

#include <cstddef>

#include "bench/bench_timing.h"
#include "bench/grid_particles.h"

namespace granary::bench {

struct OpenVdbTrilinearRun {
    Times build;                  ///< point index grid, PointDataGrid, mass and velocity attributes
    Times mass;                   ///< rasterizeTrilinear of the mass (collocated, scalar)
    Times velocity;               ///< rasterizeTrilinear of the velocity (collocated, Vec3)
    std::size_t mass_voxels = 0;  ///< active voxels of the mass grid
    double mass_sum = 0.0;        ///< of its active values (a check that it ran)
};

/// The particles into a PointDataGrid of voxel size `voxel` (voxel (i, j, k) centred at
/// (i, j, k)·voxel, as `granary grid`'s), then their mass and velocity rasterised.
OpenVdbTrilinearRun openvdb_trilinear(const BaselineParticles& particles, double voxel);

}  // namespace granary::bench
