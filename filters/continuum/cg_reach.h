#pragma once
// Which output leaves the coarse-graining will make: those holding a voxel centre within the
// cut-off of some particle. Found before any sums, so that the grids are allocated at (nearly)
// their final size: the candidates of a whole neighbourhood of blocks would be twice as many
// leaves on a dense bed, all zero-filled and then compacted away.

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "formats/vdb/voxel_grid.h"

namespace granary::continuum::detail {

/// A block: 2³ output leaves (16³ voxels), the unit the coarse-graining bins particles into and
/// gathers sums over.
inline constexpr int kBlockLog2 = grid::kLeafLog2 + 1;
inline constexpr int kBlockDim = 1 << kBlockLog2;  // voxels per block edge: two leaves

/// The origin of the block that holds voxel (i, j, k).
[[nodiscard]] constexpr grid::Coord block_origin(std::int32_t i, std::int32_t j, std::int32_t k) {
    constexpr std::int32_t mask = ~(kBlockDim - 1);
    return {i & mask, j & mask, k & mask};
}

struct ReachSettings {
    double voxel_size = 0.0;               ///< H: voxel centres at index × H
    double reach = 0.0;                    ///< C·W
    std::array<std::int32_t, 3> box_lo{};  ///< the voxel index box kept (inclusive)
    std::array<std::int32_t, 3> box_hi{};
};

/// The voxel indices t along one axis with |tH − x| ≤ C·W, clipped to [lo, hi] (empty when
/// first > last), given 1/H (a multiply: this is taken per particle and block). Every user of a
/// particle's reach takes it from here, so that they agree.
[[nodiscard]] inline std::array<std::int32_t, 2> reach_range(double x, double reach, double inv_h,
                                                             std::int32_t lo, std::int32_t hi) {
    return {std::max(grid::ceil_index((x - reach) * inv_h), lo),
            std::min(grid::floor_index((x + reach) * inv_h), hi)};
}

/// The origins of the leaves reached by the particles at `xyz` (3 floats each), grouped by the
/// caller's spatial cells: `cells` are [first, last) ranges of particles lying within one block
/// of 2³ leaves (by their nearest voxel). Sorted by the block of 2³ leaves that holds them,
/// then by origin. A leaf is kept when the nearest voxel centre of its box to some particle is
/// within the reach (enlarged by a relative 1e-9, so that rounding never drops a leaf the sums
/// reach; a kept leaf that ends up with no active voxel is the caller's to drop).
[[nodiscard]] std::vector<grid::Coord> reached_leaves(
    std::span<const float> xyz, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& cells,
    const ReachSettings& s);

}  // namespace granary::continuum::detail
