#include "backends/opengl/spatial_order.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <limits>
#include <utility>

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include "core/error.h"

namespace granary::render::gl {
namespace {

constexpr int kBitsPerAxis = 10;  // 2^30 cells: far finer than any bed's particles
constexpr int kDigitBits = 10;    // radix sort digits: three passes over 30-bit codes
constexpr std::uint32_t kDigits = 1u << kDigitBits;

// The low 10 bits of v, two zero bits after each: bit k goes to bit 3k.
std::uint32_t spread_bits(std::uint32_t v) {
    v &= 0x3ffu;
    v = (v | (v << 16)) & 0x030000ffu;
    v = (v | (v << 8)) & 0x0300f00fu;
    v = (v | (v << 4)) & 0x030c30c3u;
    v = (v | (v << 2)) & 0x09249249u;
    return v;
}

struct Box {
    glm::vec3 lo{std::numeric_limits<float>::infinity()};
    glm::vec3 hi{-std::numeric_limits<float>::infinity()};
};

// One stable pass of a least-significant-digit radix sort of (code << 32 | index) by the digit
// at `shift`, in parallel blocks: per-block counts, then every block scatters its elements in
// order from its own offsets.
void radix_pass(const std::vector<std::uint64_t>& in, std::vector<std::uint64_t>& out, int shift) {
    const std::size_t n = in.size();
    const std::size_t blocks = std::clamp<std::size_t>(n / 65536, 1, 64);
    const std::size_t per = (n + blocks - 1) / blocks;
    std::vector<std::uint32_t> counts(blocks * kDigits, 0);
    auto digit = [shift](std::uint64_t e) {
        return static_cast<std::uint32_t>(e >> (32 + shift)) & (kDigits - 1);
    };
    tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
        std::uint32_t* c = &counts[b * kDigits];
        for (std::size_t i = b * per, end = std::min(n, i + per); i < end; ++i) {
            ++c[digit(in[i])];
        }
    });
    // Exclusive offsets, digit-major then block: each block's run of a digit after the earlier
    // blocks' runs of it.
    std::size_t at = 0;
    for (std::uint32_t d = 0; d < kDigits; ++d) {
        for (std::size_t b = 0; b < blocks; ++b) {
            const std::uint32_t c = counts[b * kDigits + d];
            counts[b * kDigits + d] = static_cast<std::uint32_t>(at);
            at += c;
        }
    }
    tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
        std::uint32_t* next = &counts[b * kDigits];
        for (std::size_t i = b * per, end = std::min(n, i + per); i < end; ++i) {
            out[next[digit(in[i])]++] = in[i];
        }
    });
}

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
    std::vector<std::uint64_t> keyed(n);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
        const glm::vec3 q = glm::clamp((glm::vec3(spheres[i]) - box.lo) * scale, 0.0f, kCells);
        const std::uint32_t code = spread_bits(static_cast<std::uint32_t>(q.x)) |
                                   (spread_bits(static_cast<std::uint32_t>(q.y)) << 1) |
                                   (spread_bits(static_cast<std::uint32_t>(q.z)) << 2);
        keyed[i] = (std::uint64_t{code} << 32) | i;
    });
    // Stable, so equal codes keep their input order (as a sort by (code, index) would).
    std::vector<std::uint64_t> other(n);
    for (int shift = 0; shift < 3 * kBitsPerAxis; shift += kDigitBits) {
        radix_pass(keyed, other, shift);
        keyed.swap(other);
    }
    std::vector<std::uint32_t> order(n);
    tbb::parallel_for(std::size_t{0}, n,
                      [&](std::size_t i) { order[i] = static_cast<std::uint32_t>(keyed[i]); });
    return order;
}

}  // namespace granary::render::gl
