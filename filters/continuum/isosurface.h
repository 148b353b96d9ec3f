#pragma once
// Iso-surfaces of continuum grids through OpenVDB's volumeToMesh (isosurface.cpp is the one
// file of the continuum geometry that includes OpenVDB).

#include <array>
#include <cstdint>
#include <vector>

#include "formats/vdb/voxel_grid.h"

namespace granary::continuum {

/// A triangle mesh in world coordinates with one unit normal per vertex.
struct SurfaceMesh {
    std::vector<std::array<float, 3>> vertices;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    /// Unit normals pointing towards lower values (out of a density-like field's blob).
    std::vector<std::array<float, 3>> normals;
};

/// The surface where `grid` (a vector grid's magnitude) equals `value`, inactive voxels reading
/// as the background 0. `adaptivity` in [0, 1] lets OpenVDB merge flat regions into fewer
/// triangles (0: none). Triangles are wound so their normals point to lower values. Throws
/// ValueError for a non-finite value, adaptivity outside [0, 1] or a grid that fails validate().
[[nodiscard]] SurfaceMesh isosurface(const grid::VoxelGrid& grid, float value,
                                     double adaptivity = 0.0);

}  // namespace granary::continuum
