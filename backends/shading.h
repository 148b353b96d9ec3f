#pragma once
// The shading model every CPU backend uses, as small functions on glm types (backends/README.md,
// "Shading", "Colour maps", "Transparency"). The OpenGL backend's shaders implement the same
// formulas; keep the two in step.

#include "scene/camera.h"
#include "scene/colormap.h"
#include "scene/scene.h"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace granary::render::shading {

/// Where `value` lies between lo and hi, clamped to [0, 1]; lo > hi reverses the ramp. A NaN
/// value maps to 0; lo == hi is a step: 0 below lo, 1 from lo on.
inline float ramp(float value, float lo, float hi) {
    if (lo == hi) {
        return value >= lo ? 1.0f : 0.0f;
    }
    const float t = (value - lo) / (hi - lo);
    // Written so that NaN fails both comparisons and lands on 0.
    return t > 0.0f ? (t < 1.0f ? t : 1.0f) : 0.0f;
}

/// Linear RGB of a scalar through `map` (ColorMap::named(mapping.colormap), looked up once by
/// the caller): the ramp's t sampled with ColorMap::sample_linear.
inline glm::vec3 mapped_color(const ColorMap& map, const ColorMapping& mapping, float value) {
    return map.sample_linear(ramp(value, mapping.lo, mapping.hi));
}

/// Linear RGB of item `i`: its colour, its scalar through `map`, or the element's one colour.
/// `map` may be null when `coloring.scalar` is empty.
inline glm::vec3 item_color(const Coloring& coloring, const ColorMap* map, std::size_t i) {
    if (!coloring.colors.empty()) {
        return coloring.colors[i];
    }
    if (!coloring.scalar.empty()) {
        return mapped_color(*map, coloring.mapping, coloring.scalar[i]);
    }
    return coloring.color;
}

/// Linear RGB at parameter u in [0, 1] between items i and j (tube points along a segment):
/// colours interpolate linearly; scalars interpolate first and are mapped after.
inline glm::vec3 interpolated_color(const Coloring& coloring, const ColorMap* map, std::size_t i,
                                    std::size_t j, float u) {
    if (!coloring.colors.empty()) {
        return coloring.colors[i] + (coloring.colors[j] - coloring.colors[i]) * u;
    }
    if (!coloring.scalar.empty()) {
        const float a = coloring.scalar[i];
        const float b = coloring.scalar[j];
        return mapped_color(*map, coloring.mapping, a + (b - a) * u);
    }
    return coloring.color;
}

/// Linear RGB of triangle `t` of `mesh` at its barycentric coordinates (u, v) (the point
/// (1 - u - v) a + u b + v c of the triangle's vertices a, b, c): with per-vertex scalars, the
/// scalar interpolated the same way and mapped after; otherwise the triangle's colour. `map`
/// may be null when the mesh has no scalar.
inline glm::vec3 mesh_color(const TriangleMesh& mesh, const ColorMap* map, std::size_t t, float u,
                            float v) {
    if (mesh.vertex_scalar.empty()) {
        return item_color(mesh.coloring, map, t);
    }
    const glm::uvec3& tri = mesh.triangles[t];
    const float s = (1.0f - u - v) * mesh.vertex_scalar[tri.x] + u * mesh.vertex_scalar[tri.y] +
                    v * mesh.vertex_scalar[tri.z];
    return mapped_color(*map, mesh.coloring.mapping, s);
}

/// Opacity of a scalar through an opacity ramp, clamped to [0, 1].
inline float mapped_opacity(const OpacityMapping& m, float value) {
    const float s = ramp(value, m.lo, m.hi);
    const float a = m.opacity_lo + (m.opacity_hi - m.opacity_lo) * s;
    return a > 0.0f ? (a < 1.0f ? a : 1.0f) : 0.0f;
}

/// Opacity of item `i` of an element coloured with `opacity`.
inline float item_opacity(const Opacity& opacity, std::size_t i) {
    if (opacity.scalar.empty()) {
        return opacity.opacity;
    }
    return mapped_opacity(opacity.mapping, opacity.scalar[i]);
}

/// An item is opaque (ends a ray, owns depth and ID) when its opacity is 1.
inline bool is_opaque(float opacity) {
    return opacity >= 1.0f;
}

/// Direction towards the headlight: the camera's backward axis, for both projections, so that
/// a rasteriser (which knows no per-pixel ray) lights exactly the same way.
inline glm::vec3 headlight_direction(const CameraFrame& frame) {
    return -frame.forward;
}

/// Direction towards the key light: Lights::key_direction_camera (x right, y up, z back towards
/// the viewer) in world coordinates by the camera frame, normalised.
inline glm::vec3 key_direction(const Lights& lights, const CameraFrame& frame) {
    const glm::vec3& k = lights.key_direction_camera;
    return glm::normalize(k.x * frame.right + k.y * frame.up - k.z * frame.forward);
}

/// The normal `n` (unit length) turned to face the viewer looking along `view` (unit vector
/// from the surface towards the eye): flipped when dot(n, view) < 0.
inline glm::vec3 facing(const glm::vec3& n, const glm::vec3& view) {
    return glm::dot(n, view) < 0.0f ? -n : n;
}

/// The two lights in world coordinates for one camera.
struct LightDirections {
    glm::vec3 headlight;
    glm::vec3 key;
};

inline LightDirections light_directions(const Lights& lights, const CameraFrame& frame) {
    return {headlight_direction(frame), key_direction(lights, frame)};
}

/// Terms the reference renderer adds: key-light visibility (1 lit, 0 shadowed) and ambient
/// occlusion (1 open, 0 occluded). Interactive quality leaves both at 1.
struct Occlusion {
    float shadow = 1.0f;
    float ao = 1.0f;
};

/// The Blinn–Phong highlight max(0, N·H)^shininess, H = normalize(L + V).
inline float highlight(const glm::vec3& normal, const glm::vec3& light, const glm::vec3& view,
                       const Lights& lights) {
    const glm::vec3 half = glm::normalize(light + view);
    return std::pow(std::max(0.0f, glm::dot(normal, half)), lights.shininess);
}

/// Blinn–Phong with a headlight and a key light:
///   colour = base * (ao * (ambient + I_h * max(0, N·L_h)) + I_k * shadow * max(0, N·L_k))
///          + specular * (ao * I_h * S_h + I_k * shadow * S_k)
/// with S = max(0, N·H)^shininess where N·L > 0 and 0 where the light is behind the surface,
/// H = normalize(L + V). `normal` must face the viewer (see `facing`); `view` is the unit vector
/// towards the eye (minus the ray direction); `base` is linear RGB.
inline glm::vec3 shade(const glm::vec3& base, const glm::vec3& normal, const glm::vec3& view,
                       const LightDirections& light, const Lights& lights,
                       const Occlusion& occlusion = {}) {
    const float diffuse_h = std::max(0.0f, glm::dot(normal, light.headlight));
    const float diffuse_k = std::max(0.0f, glm::dot(normal, light.key));
    const float spec_h = diffuse_h > 0.0f ? highlight(normal, light.headlight, view, lights) : 0.0f;
    const float spec_k = diffuse_k > 0.0f ? highlight(normal, light.key, view, lights) : 0.0f;
    const float key = lights.key_intensity * occlusion.shadow;
    const float head = lights.headlight_intensity * occlusion.ao;
    const float diffuse = occlusion.ao * lights.ambient + head * diffuse_h + key * diffuse_k;
    const float specular = lights.specular * (head * spec_h + key * spec_k);
    return base * diffuse + glm::vec3(specular);
}

/// Front-to-back compositing along one ray: each layer (colour c, opacity a) adds
/// (1 - A) * a * c to the colour and (1 - A) * a to the opacity A.
struct Composite {
    glm::vec3 color{0.0f};
    float alpha = 0.0f;

    void add(const glm::vec3& c, float a) {
        const float w = (1.0f - alpha) * a;
        color += w * c;
        alpha += w;
    }
    /// Layers further back can no longer show.
    [[nodiscard]] bool saturated() const { return alpha >= kSaturated; }
    /// The final colour with the background behind what was composited.
    [[nodiscard]] glm::vec3 over(const glm::vec3& background) const {
        return color + (1.0f - alpha) * background;
    }

    static constexpr float kSaturated = 0.999f;
};

/// At most this many layers are composited along one ray; what lies behind is background.
inline constexpr int kMaxLayers = 64;

}  // namespace granary::render::shading
