#pragma once
// VoxelGrids built from formulas for the continuum geometry tests: the voxels of an index box for
// which `active` holds, each holding `value` at its centre (i, j, k) × h.

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "formats/vdb/voxel_grid.h"

namespace granary::testing {

using WorldPoint = std::array<double, 3>;

/// Index boxes [lo, hi] (inclusive), e.g. two far apart for a sparse grid.
using IndexBoxes = std::vector<std::array<grid::Coord, 2>>;

/// A grid of `components` (1 or 3) per voxel over the index boxes.
inline grid::VoxelGrid formula_grid(
    std::string name, double h, const IndexBoxes& boxes, int components,
    const std::function<bool(const WorldPoint&)>& active,
    const std::function<std::array<float, 3>(const WorldPoint&)>& value) {
    struct Leaf {
        grid::ActiveMask mask;
        std::vector<float> values;
    };
    std::map<grid::Coord, Leaf> leaves;
    for (const auto& [lo, hi] : boxes) {
        for (std::int32_t i = lo[0]; i <= hi[0]; ++i) {
            for (std::int32_t j = lo[1]; j <= hi[1]; ++j) {
                for (std::int32_t k = lo[2]; k <= hi[2]; ++k) {
                    const WorldPoint p{i * h, j * h, k * h};
                    if (!active(p)) {
                        continue;
                    }
                    auto& leaf = leaves[grid::leaf_origin(i, j, k)];
                    leaf.values.resize(static_cast<std::size_t>(grid::kLeafVoxels * components));
                    const int o = grid::leaf_offset(i, j, k);
                    leaf.mask.set(o);
                    const auto v = value(p);
                    for (int c = 0; c < components; ++c) {
                        leaf.values[static_cast<std::size_t>(o * components + c)] = v[c];
                    }
                }
            }
        }
    }
    std::vector<grid::Coord> origins;
    std::vector<grid::ActiveMask> masks;
    grid::VoxelGrid g;
    g.name = std::move(name);
    g.components = components;
    for (auto& [origin, leaf] : leaves) {
        origins.push_back(origin);
        masks.push_back(leaf.mask);
        g.values.insert(g.values.end(), leaf.values.begin(), leaf.values.end());
    }
    g.topology = std::make_shared<grid::LeafTopology>(h, std::move(origins), std::move(masks));
    return g;
}

/// A scalar grid (components 1).
inline grid::VoxelGrid scalar_grid(std::string name, double h, const IndexBoxes& boxes,
                                   const std::function<bool(const WorldPoint&)>& active,
                                   const std::function<double(const WorldPoint&)>& value) {
    return formula_grid(std::move(name), h, boxes, 1, active, [&](const WorldPoint& p) {
        return std::array<float, 3>{static_cast<float>(value(p)), 0.0f, 0.0f};
    });
}

}  // namespace granary::testing
