#pragma once
// Deterministic random numbers for reference renders: a counter-based generator keyed by
// (seed, pixel, sample), so every pixel's samples are the same whichever thread draws them
// and in whatever order, and two renders with one seed are bit-identical.

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace granary::render::embree {

/// SplitMix64's finaliser: a bijection of 64-bit words that spreads every input bit.
inline std::uint64_t mix64(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

class SampleRng {
  public:
    SampleRng(std::uint64_t seed, std::uint64_t pixel, std::uint64_t sample)
        : state_(mix64(mix64(mix64(seed) ^ pixel) ^ sample)) {}

    /// Uniform in [0, 1): 24 random bits, exact in a float.
    float uniform() {
        state_ += 0x9e3779b97f4a7c15ULL;
        return static_cast<float>(mix64(state_) >> 40) * 0x1.0p-24f;
    }

  private:
    std::uint64_t state_;
};

/// Position within a pixel (each coordinate in [0, 1)) of sample `s` of `count`: jittered in
/// its cell of a √count × √count grid when count is a square, else uniform over the pixel.
inline glm::vec2 pixel_sample(int s, int count, SampleRng& rng) {
    const float jx = rng.uniform();
    const float jy = rng.uniform();
    const int n = static_cast<int>(std::lround(std::sqrt(static_cast<double>(count))));
    if (n * n != count) {
        return {jx, jy};
    }
    const float cell = 1.0f / static_cast<float>(n);
    const int column = s % n;  // the sample's cell in an n × n grid
    const int row = s / n;
    return {(static_cast<float>(column) + jx) * cell, (static_cast<float>(row) + jy) * cell};
}

/// A direction around the unit normal `n` with density cos(θ)/π (for ambient occlusion).
inline glm::vec3 cosine_direction(const glm::vec3& n, float u1, float u2) {
    // An orthonormal basis from one vector without branches on its direction (Duff et al. 2017).
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float b = n.x * n.y * a;
    const glm::vec3 t(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
    const glm::vec3 bt(b, sign + n.y * n.y * a, -n.y);
    const float r = std::sqrt(u1);
    const float phi = 6.2831853071795864f * u2;
    const float z = std::sqrt(std::max(0.0f, 1.0f - u1));
    return glm::normalize(r * std::cos(phi) * t + r * std::sin(phi) * bt + z * n);
}

}  // namespace granary::render::embree
