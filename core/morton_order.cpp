#include "core/morton_order.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace granary {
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

using Box = std::array<float, 6>;  // lo x y z, hi x y z

Box finite_box(std::span<const float> xyz, std::size_t stride, std::size_t n) {
    const Box empty = {
        std::numeric_limits<float>::infinity(),  std::numeric_limits<float>::infinity(),
        std::numeric_limits<float>::infinity(),  -std::numeric_limits<float>::infinity(),
        -std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()};
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n), empty,
        [&](const tbb::blocked_range<std::size_t>& r, Box b) {
            for (std::size_t i = r.begin(); i != r.end(); ++i) {
                for (std::size_t a = 0; a < 3; ++a) {
                    const float v = xyz[stride * i + a];
                    if (std::isfinite(v)) {
                        b[a] = std::min(b[a], v);
                        b[a + 3] = std::max(b[a + 3], v);
                    }
                }
            }
            return b;
        },
        [](Box a, const Box& b) {
            for (std::size_t k = 0; k < 3; ++k) {
                a[k] = std::min(a[k], b[k]);
                a[k + 3] = std::max(a[k + 3], b[k + 3]);
            }
            return a;
        });
}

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

std::uint32_t cell(float v, float lo, float scale) {
    constexpr float kCells = static_cast<float>((1u << kBitsPerAxis) - 1u);
    const float q = std::isfinite(v) ? std::clamp((v - lo) * scale, 0.0f, kCells) : 0.0f;
    return static_cast<std::uint32_t>(q);
}

}  // namespace

std::vector<std::uint32_t> morton_order(std::span<const float> xyz, std::size_t stride) {
    if (stride < 3) {
        throw ValueError(fmt::format("points of {} floats have no x y z", stride));
    }
    const std::size_t n = xyz.size() / stride;
    if (n > std::numeric_limits<std::uint32_t>::max()) {
        throw ValueError(fmt::format("{} points to order: at most 2^32 - 1", n));
    }
    const Box box = finite_box(xyz, stride, n);
    constexpr float kCells = static_cast<float>((1u << kBitsPerAxis) - 1u);
    std::array<float, 3> scale{};
    for (std::size_t a = 0; a < 3; ++a) {
        const float extent = box[a + 3] - box[a];
        scale[a] = extent > 0.0f && std::isfinite(extent) ? kCells / extent : 0.0f;
    }
    std::vector<std::uint64_t> keyed(n);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
        const float* p = xyz.data() + stride * i;
        const std::uint32_t code = spread_bits(cell(p[0], box[0], scale[0])) |
                                   (spread_bits(cell(p[1], box[1], scale[1])) << 1) |
                                   (spread_bits(cell(p[2], box[2], scale[2])) << 2);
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

}  // namespace granary
