#pragma once
// VoxelGrids built from formulas for the continuum geometry tests: the voxels of an index box for
// which `active` holds, each holding `value` at its centre (i, j, k) × h.

#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <numbers>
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

/// The solid fraction of a ball blurred by a Gaussian, as coarse-graining makes it: the level
/// fraction(radius) is the sphere of that radius.
struct BlurredBall {
    WorldPoint centre{};
    double radius = 1.0;
    double width = 0.1;  ///< the Gaussian's standard deviation W
    double voxel = 0.1;

    /// The probability that a point r from the centre, moved by N(0, W²) in each axis, lands in
    /// the ball (the radial shell integral; checked against a Monte Carlo estimate):
    /// ν(r) = ½[erf((R−r)/(√2W)) + erf((R+r)/(√2W))]
    ///        − (W/r)/√(2π) [e^{−(r−R)²/2W²} − e^{−(r+R)²/2W²}].
    [[nodiscard]] double fraction(double r) const {
        const double s = std::sqrt(2.0) * width;
        const double g = 2 * width * width;
        if (r < 1e-9) {  // the limit r → 0
            return std::erf(radius / s) - std::sqrt(2.0 / std::numbers::pi) * radius / width *
                                              std::exp(-radius * radius / g);
        }
        const double erfs = 0.5 * (std::erf((radius - r) / s) + std::erf((radius + r) / s));
        const double gauss =
            std::exp(-(r - radius) * (r - radius) / g) - std::exp(-(r + radius) * (r + radius) / g);
        return erfs - width / r / std::sqrt(2.0 * std::numbers::pi) * gauss;
    }

    [[nodiscard]] double distance(const WorldPoint& p) const {
        return std::hypot(p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]);
    }

    /// The voxels within R + 5W of the centre (ν > 10⁻⁶ there) holding ν; a vector grid
    /// (components 3) holds ν times a fixed unit vector.
    [[nodiscard]] grid::VoxelGrid grid(int components, std::string name = "solid_fraction") const {
        const auto reach = static_cast<std::int32_t>(std::ceil((radius + 5 * width) / voxel)) + 1;
        grid::Coord lo{};
        grid::Coord hi{};
        for (int a = 0; a < 3; ++a) {
            const auto c = static_cast<std::int32_t>(std::lround(centre[a] / voxel));
            lo[a] = c - reach;
            hi[a] = c + reach;
        }
        return formula_grid(
            std::move(name), voxel, {{lo, hi}}, components,
            [&](const WorldPoint& p) { return distance(p) < radius + 5 * width; },
            [&](const WorldPoint& p) {
                const auto nu = static_cast<float>(fraction(distance(p)));
                return components == 1 ? std::array<float, 3>{nu, 0.0f, 0.0f}
                                       : std::array<float, 3>{0.6f * nu, 0.0f, -0.8f * nu};
            });
    }
};

}  // namespace granary::testing
