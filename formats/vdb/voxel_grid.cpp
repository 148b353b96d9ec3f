#include "formats/vdb/voxel_grid.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace granary::grid {
namespace {

std::uint64_t pack(const Coord& origin) {
    return origin_key(origin, kLeafLog2);
}

}  // namespace

std::uint64_t origin_key(const Coord& origin, int log2) {
    const auto axis = [log2](std::int32_t v) {
        return static_cast<std::uint64_t>(static_cast<std::uint32_t>(v >> log2)) & 0x1FFFFF;
    };
    return (axis(origin[0]) << 42) | (axis(origin[1]) << 21) | axis(origin[2]);
}

int ActiveMask::count() const {
    int n = 0;
    for (const auto w : words) {
        n += std::popcount(w);
    }
    return n;
}

bool ActiveMask::any() const {
    return std::any_of(words.begin(), words.end(), [](std::uint64_t w) { return w != 0; });
}

LeafTopology::LeafTopology(double voxel_size, std::vector<Coord> origins,
                           std::vector<ActiveMask> masks)
    : voxel_size_(voxel_size), origins_(std::move(origins)), masks_(std::move(masks)) {
    if (!(voxel_size_ > 0.0) || !std::isfinite(voxel_size_)) {
        throw ValueError(fmt::format("voxel size {} must be positive and finite", voxel_size_));
    }
    if (origins_.size() != masks_.size()) {
        throw ValueError(
            fmt::format("{} leaf origins but {} masks", origins_.size(), masks_.size()));
    }
    index_.reserve(origins_.size());
    for (std::size_t n = 0; n < origins_.size(); ++n) {
        const auto& o = origins_[n];
        if (o != leaf_origin(o[0], o[1], o[2]) ||
            !index_.emplace(pack(o), static_cast<std::uint32_t>(n)).second) {
            throw ValueError(
                fmt::format("leaf {} at ({}, {}, {}) is not a leaf origin or is "
                            "there twice",
                            n, o[0], o[1], o[2]));
        }
    }
}

std::optional<std::size_t> LeafTopology::find_leaf(std::int32_t i, std::int32_t j,
                                                   std::int32_t k) const {
    const auto it = index_.find(pack(leaf_origin(i, j, k)));
    if (it == index_.end()) {
        return std::nullopt;
    }
    return it->second;
}

std::uint64_t LeafTopology::active_voxel_count() const {
    std::uint64_t n = 0;
    for (const auto& m : masks_) {
        n += static_cast<std::uint64_t>(m.count());
    }
    return n;
}

std::optional<std::array<Coord, 2>> LeafTopology::active_index_bounds() const {
    constexpr auto kMax = std::numeric_limits<std::int32_t>::max();
    std::array<Coord, 2> b{Coord{kMax, kMax, kMax}, Coord{-kMax, -kMax, -kMax}};
    bool any = false;
    for (std::size_t n = 0; n < origins_.size(); ++n) {
        for (int o = 0; o < kLeafVoxels; ++o) {
            if (!masks_[n].test(o)) {
                continue;
            }
            const Coord v{origins_[n][0] + (o >> 6), origins_[n][1] + ((o >> 3) & 7),
                          origins_[n][2] + (o & 7)};
            for (int a = 0; a < 3; ++a) {
                b[0][a] = std::min(b[0][a], v[a]);
                b[1][a] = std::max(b[1][a], v[a]);
            }
            any = true;
        }
    }
    if (!any) {
        return std::nullopt;
    }
    return b;
}

float VoxelGrid::voxel(std::int32_t i, std::int32_t j, std::int32_t k, int c) const {
    const auto leaf = topology->find_leaf(i, j, k);
    if (!leaf) {
        return 0.0f;
    }
    const int o = leaf_offset(i, j, k);
    if (!topology->masks()[*leaf].test(o)) {
        return 0.0f;
    }
    return values[(*leaf * kLeafVoxels + static_cast<std::size_t>(o)) * components + c];
}

bool VoxelGrid::active(std::int32_t i, std::int32_t j, std::int32_t k) const {
    const auto leaf = topology->find_leaf(i, j, k);
    return leaf && topology->masks()[*leaf].test(leaf_offset(i, j, k));
}

void VoxelGrid::validate() const {
    if (components != 1 && components != 3) {
        throw ValueError(
            fmt::format("grid '{}': {} components (must be 1 or 3)", name, components));
    }
    if (!topology) {
        throw ValueError(fmt::format("grid '{}' has no topology", name));
    }
    const auto expected =
        topology->leaf_count() * kLeafVoxels * static_cast<std::size_t>(components);
    if (values.size() != expected) {
        throw ValueError(
            fmt::format("grid '{}': {} values for {} leaves of {} components "
                        "(expected {})",
                        name, values.size(), topology->leaf_count(), components, expected));
    }
}

namespace {

// The leaf index of each of the eight corners around `base` (nullopt: no leaf there). One
// lookup when the corners share a leaf, as they do unless `base` is on a leaf's last layer.
std::array<std::optional<std::size_t>, 8> corner_leaves(const LeafTopology& t,
                                                        const std::array<std::int32_t, 3>& base) {
    std::array<std::optional<std::size_t>, 8> leaves;
    constexpr std::int32_t kLast = kLeafDim - 1;
    if ((base[0] & kLast) != kLast && (base[1] & kLast) != kLast && (base[2] & kLast) != kLast) {
        leaves.fill(t.find_leaf(base[0], base[1], base[2]));
        return leaves;
    }
    for (int corner = 0; corner < 8; ++corner) {
        leaves[corner] = t.find_leaf(base[0] + ((corner >> 2) & 1), base[1] + ((corner >> 1) & 1),
                                     base[2] + (corner & 1));
    }
    return leaves;
}

}  // namespace

GridSample sample_trilinear(const VoxelGrid& grid, const std::array<double, 3>& p) {
    GridSample s;
    const double h = grid.voxel_size();
    std::array<std::int32_t, 3> base{};
    std::array<double, 3> frac{};
    for (int a = 0; a < 3; ++a) {
        const double u = p[a] / h;
        const double f = std::floor(u);
        base[a] = static_cast<std::int32_t>(f);
        frac[a] = u - f;
    }
    const auto leaves = corner_leaves(*grid.topology, base);
    std::array<double, 3> sum{};
    for (int corner = 0; corner < 8; ++corner) {
        const int di = (corner >> 2) & 1;
        const int dj = (corner >> 1) & 1;
        const int dk = corner & 1;
        const auto& leaf = leaves[corner];
        if (!leaf) {
            continue;
        }
        const int o = leaf_offset(base[0] + di, base[1] + dj, base[2] + dk);
        if (!grid.topology->masks()[*leaf].test(o)) {
            continue;
        }
        const double w = (di != 0 ? frac[0] : 1.0 - frac[0]) * (dj != 0 ? frac[1] : 1.0 - frac[1]) *
                         (dk != 0 ? frac[2] : 1.0 - frac[2]);
        ++s.active_corners;
        const float* v =
            &grid.values[(*leaf * kLeafVoxels + static_cast<std::size_t>(o)) * grid.components];
        for (int c = 0; c < grid.components; ++c) {
            sum[c] += w * v[c];
        }
    }
    for (int c = 0; c < 3; ++c) {
        s.value[c] = static_cast<float>(sum[c]);
    }
    return s;
}

}  // namespace granary::grid
