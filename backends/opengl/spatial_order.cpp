#include "backends/opengl/spatial_order.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <limits>
#include <utility>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include "core/error.h"

namespace granary::render::gl {
namespace {

constexpr int kBitsPerAxis = 21;

// The low 21 bits of v, two zero bits after each: bit k goes to bit 3k.
std::uint64_t spread_bits(std::uint64_t v) {
    v &= 0x1fffffu;
    v = (v | (v << 32)) & 0x1f00000000ffffu;
    v = (v | (v << 16)) & 0x1f0000ff0000ffu;
    v = (v | (v << 8)) & 0x100f00f00f00f00fu;
    v = (v | (v << 4)) & 0x10c30c30c30c30c3u;
    v = (v | (v << 2)) & 0x1249249249249249u;
    return v;
}

struct Box {
    glm::vec3 lo{std::numeric_limits<float>::infinity()};
    glm::vec3 hi{-std::numeric_limits<float>::infinity()};
};

}  // namespace

std::vector<std::uint32_t> morton_order(const std::vector<glm::vec4>& spheres) {
    const std::size_t n = spheres.size();
    if (n > std::numeric_limits<std::uint32_t>::max()) {
        throw ValueError(fmt::format("{} particles in one batch: the GPU indexes at most 2^32", n));
    }
    const Box box = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n), Box{},
        [&](const tbb::blocked_range<std::size_t>& r, Box b) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                b.lo = glm::min(b.lo, glm::vec3(spheres[i]));
                b.hi = glm::max(b.hi, glm::vec3(spheres[i]));
            }
            return b;
        },
        [](const Box& a, const Box& b) {
            return Box{glm::min(a.lo, b.lo), glm::max(a.hi, b.hi)};
        });
    constexpr float kCells = static_cast<float>((1u << kBitsPerAxis) - 1u);
    const glm::vec3 extent = box.hi - box.lo;
    const glm::vec3 scale(extent.x > 0.0f ? kCells / extent.x : 0.0f,
                          extent.y > 0.0f ? kCells / extent.y : 0.0f,
                          extent.z > 0.0f ? kCells / extent.z : 0.0f);
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(n);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
        const glm::vec3 q = glm::clamp((glm::vec3(spheres[i]) - box.lo) * scale, 0.0f, kCells);
        const std::uint64_t code = spread_bits(static_cast<std::uint64_t>(q.x)) |
                                   (spread_bits(static_cast<std::uint64_t>(q.y)) << 1) |
                                   (spread_bits(static_cast<std::uint64_t>(q.z)) << 2);
        keyed[i] = {code, static_cast<std::uint32_t>(i)};
    });
    tbb::parallel_sort(keyed.begin(), keyed.end());
    std::vector<std::uint32_t> order(n);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) { order[i] = keyed[i].second; });
    return order;
}

}  // namespace granary::render::gl
