#pragma once
// A scene: value types every backend renders (particles, triangle meshes, tubes, camera,
// lights, background). Arrays are the caller's; `validate()` checks their sizes and values so a
// backend never indexes past them.

#include "scene/camera.h"

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace granary::render {

/// A scalar through a colour map: t = (value - lo) / (hi - lo), clamped to [0, 1].
struct ColorMapping {
    std::string colormap = "viridis";
    float lo = 0.0f;
    float hi = 1.0f;
};

/// A scalar through a linear opacity ramp: opacity_lo at value lo, opacity_hi at hi, clamped.
struct OpacityMapping {
    float lo = 0.0f;
    float hi = 1.0f;
    float opacity_lo = 0.0f;
    float opacity_hi = 1.0f;
};

/// How an element is coloured: one colour, a per-item colour, or a per-item scalar.
struct Coloring {
    glm::vec3 color{0.8f, 0.8f, 0.8f};  // linear RGB, used when both arrays are empty
    std::vector<glm::vec3> colors;      // linear RGB per item, else empty
    std::vector<float> scalar;          // per item, else empty; mapped by `mapping`
    ColorMapping mapping;
};

/// How opaque an element is: one opacity, or a per-item scalar through an opacity ramp.
struct Opacity {
    float opacity = 1.0f;       // used when scalar is empty
    std::vector<float> scalar;  // per item, else empty
    OpacityMapping mapping;
};

struct ParticleBatch {
    std::string name;
    /// Centre and radius per particle, in the layout Embree's sphere points share.
    std::vector<glm::vec4> spheres;
    /// 64-bit ID per particle (the store's persistent IDs); empty means the index.
    std::vector<std::uint64_t> ids;
    Coloring coloring;
    Opacity opacity;

    [[nodiscard]] std::size_t size() const { return spheres.size(); }
    [[nodiscard]] std::uint64_t id(std::size_t i) const { return ids.empty() ? i : ids[i]; }
    void validate() const;
};

struct TriangleMesh {
    std::string name;
    std::vector<glm::vec3> vertices;
    std::vector<glm::uvec3> triangles;
    /// Per triangle (colors, scalar) or one colour.
    Coloring coloring;
    /// Per vertex, else empty: a scalar interpolated over each triangle and mapped per pixel
    /// through `coloring.mapping` (scene/README.md, "Colour"); excludes coloring's arrays.
    std::vector<float> vertex_scalar;
    float opacity = 1.0f;
    /// The colour map of a scalar in use (per triangle or per vertex).
    [[nodiscard]] bool scalar_colored() const {
        return !coloring.scalar.empty() || !vertex_scalar.empty();
    }
    void validate() const;
};

/// Polylines drawn as round tubes of one radius (pathlines, streamlines).
struct TubeSet {
    std::string name;
    std::vector<glm::vec3> points;
    /// Line i is points[line_starts[i]] … points[line_starts[i + 1] - 1]; size = lines + 1.
    std::vector<std::uint32_t> line_starts;
    float radius = 0.001f;
    /// Per point (colors, scalar; interpolated along a segment) or one colour.
    Coloring coloring;
    [[nodiscard]] std::size_t line_count() const {
        return line_starts.empty() ? 0 : line_starts.size() - 1;
    }
    void validate() const;
};

/// The two lights of the shading model (backends/README.md, "Shading").
struct Lights {
    /// Key light direction *towards* the light, in camera coordinates (x right, y up, z back
    /// towards the viewer): above left, in front.
    glm::vec3 key_direction_camera{-0.5f, 0.6f, 0.62f};
    float key_intensity = 0.75f;
    float headlight_intensity = 0.35f;
    float ambient = 0.12f;
    float specular = 0.25f;
    float shininess = 32.0f;
};

struct Scene {
    std::vector<ParticleBatch> particles;
    std::vector<TriangleMesh> meshes;
    std::vector<TubeSet> tubes;
    Camera camera;
    Lights lights;
    glm::vec3 background{1.0f, 1.0f, 1.0f};  // linear RGB

    /// Bounds of everything in the scene (spheres with their radii, tubes with theirs).
    [[nodiscard]] Bounds bounds() const;
    /// Checks every element; throws ValueError naming the element and what is wrong.
    void validate() const;
    /// Framebuffer::object of element kind/index: particles first, then meshes, then tubes.
    [[nodiscard]] std::uint32_t object_of_particles(std::size_t batch) const {
        return static_cast<std::uint32_t>(1 + batch);
    }
    [[nodiscard]] std::uint32_t object_of_mesh(std::size_t mesh) const {
        return static_cast<std::uint32_t>(1 + particles.size() + mesh);
    }
    [[nodiscard]] std::uint32_t object_of_tubes(std::size_t set) const {
        return static_cast<std::uint32_t>(1 + particles.size() + meshes.size() + set);
    }
};

}  // namespace granary::render
