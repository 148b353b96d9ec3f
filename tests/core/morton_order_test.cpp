// The Morton order of the store's rows and the OpenGL backend's uploads: a permutation, cells
// before neighbouring cells, stable for equal codes, local enough to matter, any stride, and
// non-finite coordinates placed rather than trusted.
#include "core/morton_order.h"

#include "core/error.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

namespace granary {
namespace {

// The points of an n × n × n grid of unit spacing, shuffled.
std::vector<glm::vec4> shuffled_grid(int n, std::uint32_t seed) {
    std::vector<glm::vec4> out;
    for (int z = 0; z < n; ++z) {
        for (int y = 0; y < n; ++y) {
            for (int x = 0; x < n; ++x) {
                out.emplace_back(static_cast<float>(x), static_cast<float>(y),
                                 static_cast<float>(z), 0.5f);
            }
        }
    }
    std::mt19937 rng(seed);
    std::shuffle(out.begin(), out.end(), rng);
    return out;
}

std::vector<std::uint32_t> morton_order(const std::vector<glm::vec4>& p) {
    return granary::morton_order(std::span(reinterpret_cast<const float*>(p.data()), 4 * p.size()),
                                 4);
}

double mean_step(const std::vector<glm::vec4>& p, const std::vector<std::uint32_t>& order) {
    double sum = 0.0;
    for (std::size_t k = 1; k < order.size(); ++k) {
        sum += glm::distance(glm::vec3(p[order[k - 1]]), glm::vec3(p[order[k]]));
    }
    return sum / static_cast<double>(order.size() - 1);
}

TEST(MortonOrder, IsAPermutationThatWalksTheGridCellByCell) {
    const auto p = shuffled_grid(32, 3);
    const auto order = morton_order(p);
    ASSERT_EQ(order.size(), p.size());
    std::vector<std::uint32_t> sorted = order;
    std::sort(sorted.begin(), sorted.end());
    std::vector<std::uint32_t> all(p.size());
    std::iota(all.begin(), all.end(), 0u);
    EXPECT_EQ(sorted, all);
    // The Z curve visits each 2 × 2 × 2 block whole, and each 4 × 4 × 4 block whole: the
    // first 8 points are the cube at the origin, the first 64 the block of side 4.
    for (std::size_t k = 0; k < 64; ++k) {
        const glm::vec3 q(p[order[k]]);
        EXPECT_LT(std::max({q.x, q.y, q.z}), k < 8 ? 2.0f : 4.0f) << k;
    }
    // Consecutive points are neighbours on average (a random order steps ~ 17 spacings).
    std::vector<std::uint32_t> input(p.size());
    std::iota(input.begin(), input.end(), 0u);
    EXPECT_LT(mean_step(p, order), 2.0);
    EXPECT_GT(mean_step(p, input), 10.0);
}

TEST(MortonOrder, EqualPointsKeepTheirInputOrderAndFlatSetsWork) {
    // All in one plane (no extent in z), with duplicates.
    std::vector<glm::vec4> p = {{1, 1, 0, 1}, {0, 0, 0, 1}, {1, 1, 0, 1}, {0, 0, 0, 1}};
    EXPECT_EQ(morton_order(p), (std::vector<std::uint32_t>{1, 3, 0, 2}));
    EXPECT_EQ(morton_order({glm::vec4(5.0f)}), (std::vector<std::uint32_t>{0}));
    EXPECT_TRUE(morton_order(std::vector<glm::vec4>{}).empty());
}

TEST(MortonOrder, ThreeFloatPointsAndNonFiniteCoordinates) {
    // x y z triples; a NaN or infinite coordinate counts as the low side of the finite box.
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    const std::vector<float> xyz = {3, 3, 3, nan, 0, 0, 0, 0, 0, inf, 3, 3, 1, 1, 1};
    EXPECT_EQ(granary::morton_order(xyz, 3), (std::vector<std::uint32_t>{1, 2, 4, 3, 0}));
    EXPECT_THROW((void)granary::morton_order(xyz, 2), ValueError);
}

}  // namespace
}  // namespace granary
