#pragma once
// A plane cut through a continuum grid: the plane sampled on a regular triangulated lattice
// (one voxel apart, in a 2D frame of the plane) where the field is active, with the field's
// trilinear value (a vector grid's magnitude) at every lattice point. Only the active leaves the
// plane crosses are visited, so a sparse grid never costs a dense box of its bounds.

#include <array>
#include <cstdint>
#include <vector>

#include "formats/vdb/voxel_grid.h"

namespace granary::continuum {

/// A triangulated plane section of a grid, in world coordinates.
struct SliceMesh {
    std::vector<std::array<float, 3>> vertices;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    /// The field's value at each vertex (a vector grid's magnitude).
    std::vector<float> values;
};

/// The plane through `origin` with normal `normal` (any nonzero length) cut through the active
/// region of `grid`. A lattice point is kept when all eight voxels around it are active (its
/// trilinear sample uses no background value), a triangle when its three points are kept.
/// Throws ValueError for a zero or non-finite normal or a grid that fails validate().
[[nodiscard]] SliceMesh slice_grid(const grid::VoxelGrid& grid, const std::array<double, 3>& origin,
                                   const std::array<double, 3>& normal);

}  // namespace granary::continuum
