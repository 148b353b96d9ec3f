#pragma once
// OpenVDB files (.vdb) of voxel grids: the only place that includes OpenVDB besides the filters
// that need its algorithms (formats/vdb/README.md). Float grids and Vec3s grids (vector type
// set: contravariant-relative for velocities, as Houdini and Blender expect) with one uniform
// linear transform of voxel size H, so voxel (i, j, k) has its centre at (i, j, k) × H.

#include <filesystem>
#include <string>
#include <vector>

#include "formats/vdb/voxel_grid.h"

namespace granary::grid {

/// Writes `grids` and the file metadata `metadata` to `path` atomically (a staged file renamed
/// into place once complete); grid names must be unique. Throws IoError naming the file.
void write_vdb(const std::filesystem::path& path, const std::vector<VoxelGrid>& grids,
               const GridFileMetadata& metadata);

/// The names of the grids in `path`, in file order, with their value type ("float", "vec3s",
/// …). Throws IoError (unreadable, not an OpenVDB file) naming the file.
struct GridInfo {
    std::string name;
    std::string value_type;
    double voxel_size = 0.0;
    std::uint64_t active_voxels = 0;
};
std::vector<GridInfo> list_vdb(const std::filesystem::path& path);

/// Reads grid `name` of `path` (a float or Vec3s grid with a uniform scale transform and no
/// offset). Throws ValueError naming the file and listing its grids when there is no such grid
/// or it has another type or transform.
VoxelGrid read_vdb_grid(const std::filesystem::path& path, const std::string& name);

/// The file metadata of `path`.
GridFileMetadata read_vdb_metadata(const std::filesystem::path& path);

}  // namespace granary::grid
