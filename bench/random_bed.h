#pragma once
// The benchmarks' particle bed: uniform random spheres in a 1 x 1 x 0.5 box, dense and
// overlapping, coloured by height, and the camera that looks at it (render_bench, opengl_bench,
// vtk_sphere_baseline use the same particles and view).

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "scene/camera.h"
#include "scene/scene.h"

namespace granary::bench {

inline constexpr double kSolidFraction = 0.4;  // sum of sphere volumes / box volume
inline constexpr glm::vec3 kBox{1.0f, 1.0f, 0.5f};
inline constexpr double kRadiusLo = 0.5;  // radii uniform in [lo, 1] x r0

// N spheres with uniform random centres in kBox and radii uniform in [kRadiusLo, 1] x r0, r0
// chosen so that their volumes add up to kSolidFraction of the box; coloured by height through
// viridis, with 64-bit IDs as the store gives them.
inline render::ParticleBatch random_bed(std::size_t n, std::uint64_t seed, float& r0_out) {
    // E[u^3] for u uniform in [a, 1]: (1 - a^4) / (4 (1 - a)).
    const double mean_u3 = (1.0 - std::pow(kRadiusLo, 4)) / (4.0 * (1.0 - kRadiusLo));
    const double box_volume = double{kBox.x} * kBox.y * kBox.z;
    const double r0 = std::cbrt(kSolidFraction * box_volume /
                                (static_cast<double>(n) * 4.0 / 3.0 * std::numbers::pi * mean_u3));
    r0_out = static_cast<float>(r0);
    render::ParticleBatch b;
    b.name = "bed";
    b.spheres.resize(n);
    b.ids.resize(n);
    b.coloring.scalar.resize(n);
    b.coloring.mapping = {"viridis", 0.0f, kBox.z};
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> ux(0.0f, kBox.x);
    std::uniform_real_distribution<float> uy(0.0f, kBox.y);
    std::uniform_real_distribution<float> uz(0.0f, kBox.z);
    std::uniform_real_distribution<float> ur(static_cast<float>(kRadiusLo * r0),
                                             static_cast<float>(r0));
    for (std::size_t i = 0; i < n; ++i) {
        const float x = ux(rng);
        const float y = uy(rng);
        const float z = uz(rng);
        b.spheres[i] = glm::vec4(x, y, z, ur(rng));
        b.coloring.scalar[i] = z;
        b.ids[i] = 1 + i;
    }
    return b;
}

// A camera looking at the bed from the front right and above, fitted to its bounds.
inline render::Camera bed_camera(const render::Bounds& bounds, int width, int height) {
    render::Camera c;
    c.projection = render::Projection::perspective;
    c.look_at = bounds.center();
    c.eye = c.look_at + glm::vec3(0.55f, -1.0f, 0.6f);
    c.up = glm::vec3(0.0f, 0.0f, 1.0f);
    c.fov_y_degrees = 30.0f;
    c.auto_fit = true;
    return render::fit_camera(c, bounds, width, height);
}

}  // namespace granary::bench
