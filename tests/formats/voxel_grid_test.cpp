// VoxelGrid: leaf layout as OpenVDB numbers it, topology checks, and trilinear sampling that
// reproduces a linear field exactly everywhere inside the active voxels, across leaf borders
// and at negative indices, counting inactive corners as the background.
#include "formats/vdb/voxel_grid.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"

namespace granary::grid {
namespace {

double linear(const std::array<double, 3>& p) {
    return 2.0 * p[0] - 3.0 * p[1] + 0.5 * p[2] + 1.0;
}

// Every voxel with index in [-12, 11]³ active, holding the linear field at its centre.
VoxelGrid linear_grid(double h) {
    std::vector<Coord> origins;
    std::vector<ActiveMask> masks;
    for (int i = -16; i <= 8; i += 8) {
        for (int j = -16; j <= 8; j += 8) {
            for (int k = -16; k <= 8; k += 8) {
                origins.push_back({i, j, k});
                masks.emplace_back();
            }
        }
    }
    VoxelGrid g{.name = "f",
                .components = 1,
                .topology = nullptr,
                .values = std::vector<float>(origins.size() * kLeafVoxels)};
    for (std::size_t n = 0; n < origins.size(); ++n) {
        for (int o = 0; o < kLeafVoxels; ++o) {
            const Coord v{origins[n][0] + (o >> 6), origins[n][1] + ((o >> 3) & 7),
                          origins[n][2] + (o & 7)};
            if (std::max({v[0], v[1], v[2]}) > 11 || std::min({v[0], v[1], v[2]}) < -12)
                continue;
            masks[n].set(o);
            g.values[n * kLeafVoxels + o] =
                static_cast<float>(linear({v[0] * h, v[1] * h, v[2] * h}));
        }
    }
    g.topology = std::make_shared<LeafTopology>(h, std::move(origins), std::move(masks));
    return g;
}

TEST(VoxelGrid, LeafOffsetsAndOriginsAreOpenVdbs) {
    EXPECT_EQ(leaf_offset(1, 2, 3), (1 << 6) | (2 << 3) | 3);
    EXPECT_EQ(leaf_offset(-1, -1, -1), 511);
    EXPECT_EQ(leaf_origin(-1, 8, 15), (Coord{-8, 8, 8}));
}

TEST(VoxelGrid, TrilinearSamplingReproducesALinearFieldAcrossLeaves) {
    const auto g = linear_grid(0.01);
    g.validate();
    EXPECT_EQ(g.topology->active_voxel_count(), 24U * 24U * 24U);
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-0.12, 0.11);
    for (int trial = 0; trial < 2000; ++trial) {
        const std::array<double, 3> p{u(rng), u(rng), u(rng)};
        const auto s = sample_trilinear(g, p);
        ASSERT_EQ(s.active_corners, 8);
        EXPECT_NEAR(s.value[0], linear(p), 2e-6) << p[0] << " " << p[1] << " " << p[2];
    }
    // Half a voxel outside the last layer: four corners active, the rest the background 0.
    const auto edge = sample_trilinear(g, {0.115, 0.0, 0.0});
    EXPECT_EQ(edge.active_corners, 4);
    EXPECT_NEAR(edge.value[0], 0.5 * linear({0.11, 0.0, 0.0}), 2e-6);
    EXPECT_EQ(sample_trilinear(g, {1.0, 1.0, 1.0}).active_corners, 0);
}

TEST(VoxelGrid, TopologiesMustBeUniqueLeafOrigins) {
    EXPECT_NO_THROW(LeafTopology(0.1, {{8, 0, 0}, {0, 0, 0}}, std::vector<ActiveMask>(2)));
    EXPECT_THROW(LeafTopology(0.1, {{8, 0, 0}, {8, 0, 0}}, std::vector<ActiveMask>(2)), ValueError);
    EXPECT_THROW(LeafTopology(0.1, {{3, 0, 0}}, std::vector<ActiveMask>(1)), ValueError);
    EXPECT_THROW(LeafTopology(0.0, {}, {}), ValueError);
    EXPECT_THROW(LeafTopology(0.1, {{0, 0, 0}}, {}), ValueError);
    VoxelGrid bad{
        .name = "b", .components = 2, .topology = std::make_shared<LeafTopology>(), .values = {}};
    EXPECT_THROW(bad.validate(), ValueError);
}

}  // namespace
}  // namespace granary::grid
