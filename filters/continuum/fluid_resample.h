#pragma once
// The fluid overlay: a coupled CFD–DEM run writes its fluid volume mesh (hexa8, tetra4, ...
// cells) as a part with per-node or per-element variables (gas velocity, void fraction). This
// resamples such a part onto sparse voxel grids: a voxel is active exactly when its centre lies
// inside some cell, node variables are interpolated with that cell's own shape functions
// (isoparametric, the map inverted by Newton iteration), element variables are constant per
// cell. Plain C++ and TBB; the grids are grid::VoxelGrid, which formats/vdb/vdb_file.h writes.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "formats/store/manifest.h"
#include "formats/store/step_content.h"
#include "formats/vdb/voxel_grid.h"

namespace granary::store {
class Store;
}

namespace granary::continuum {

/// min x y z, max x y z (the same type as store::Box).
using ResampleBox = std::array<double, 6>;

/// The cell types resample_fluid_part interpolates in; other volume types throw.
inline constexpr std::array<const char*, 4> kFluidCellTypes{"tetra4", "pyramid5", "penta6",
                                                            "hexa8"};

/// One grid per variable of `variables` (the store manifest's part variables, in the order of
/// `part.values`) that the part holds with 1 or 3 components, named "fluid_<variable>"; the
/// grids share one topology, active at the voxel centres (voxel (i, j, k) at (i, j, k) ×
/// voxel_size) inside some cell and, with `box`, inside it too. A voxel centre on a face shared
/// by two cells takes the value of the cell that comes first in the part. Variables the part
/// lacks are left out; other component counts are left out with a warning. Throws ValueError
/// for a part without volume elements, an unsupported volume element type (named), values or
/// connectivity that do not fit the part, or a voxel size too small for the part's extent.
std::vector<grid::VoxelGrid> resample_fluid_part(
    const store::PartStep& part, const std::vector<store::PartVariableInfo>& variables,
    double voxel_size, const std::optional<ResampleBox>& box = std::nullopt);

/// Reads the part named `part` (its name, or its number) at `step` of `store` and resamples it
/// with the manifest's part variables. Throws ValueError for a step out of range, a store
/// without parts, an unknown part (listing the parts), a part without volume elements, and as
/// resample_fluid_part does.
std::vector<grid::VoxelGrid> resample_store_fluid(
    const store::Store& store, std::size_t step, const std::string& part, double voxel_size,
    const std::optional<ResampleBox>& box = std::nullopt);

}  // namespace granary::continuum
