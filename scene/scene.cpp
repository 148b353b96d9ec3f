#include "scene/scene.h"

#include "core/error.h"
#include "scene/colormap.h"

#include <fmt/format.h>

#include <cmath>
#include <cstddef>
#include <limits>

namespace granary::render {

namespace {

// Errors name the element as "<kind> <index> '<name>'" (the index only when the scene checks).
std::string label(std::string_view kind, std::optional<std::size_t> index,
                  const std::string& name) {
    std::string out(kind);
    if (index) {
        out += fmt::format(" {}", *index);
    }
    if (!name.empty()) {
        out += fmt::format(" '{}'", name);
    }
    return out;
}

[[noreturn]] void fail(const std::string& element, const std::string& problem) {
    throw ValueError(fmt::format("{}: {}", element, problem));
}

bool finite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

bool unit_interval(float v) {
    return v >= 0.0f && v <= 1.0f;
}

// Embree names primitives with 32-bit IDs.
void check_count(const std::string& element, std::string_view what, std::size_t n) {
    if (n > std::numeric_limits<std::uint32_t>::max()) {
        fail(element, fmt::format("{} {} exceed the limit of 2^32 - 1", n, what));
    }
}

void check_mapping(const std::string& element, const ColorMapping& m) {
    if (!std::isfinite(m.lo) || !std::isfinite(m.hi)) {
        fail(element, fmt::format("colour map range [{}, {}] is not finite", m.lo, m.hi));
    }
    try {
        (void)ColorMap::named(m.colormap);
    } catch (const ValueError& e) {
        fail(element, e.what());
    }
}

void check_coloring(const std::string& element, const Coloring& c, std::size_t n,
                    std::string_view item) {
    if (!finite(c.color)) {
        fail(element, "colour is not finite");
    }
    if (!c.colors.empty() && c.colors.size() != n) {
        fail(element, fmt::format("{} colours for {} {}s", c.colors.size(), n, item));
    }
    if (!c.scalar.empty() && c.scalar.size() != n) {
        fail(element, fmt::format("{} scalar values for {} {}s", c.scalar.size(), n, item));
    }
    if (!c.colors.empty() && !c.scalar.empty()) {
        fail(element, "both per-item colours and a scalar are given; use one");
    }
    for (std::size_t i = 0; i < c.colors.size(); ++i) {
        if (!finite(c.colors[i])) {
            fail(element, fmt::format("colour of {} {} is not finite", item, i));
        }
    }
    if (!c.scalar.empty()) {
        check_mapping(element, c.mapping);
    }
}

void check_opacity(const std::string& element, const Opacity& o, std::size_t n) {
    if (!unit_interval(o.opacity)) {
        fail(element, fmt::format("opacity {} is outside [0, 1]", o.opacity));
    }
    if (o.scalar.empty()) {
        return;
    }
    if (o.scalar.size() != n) {
        fail(element, fmt::format("{} opacity scalar values for {} particles", o.scalar.size(), n));
    }
    const OpacityMapping& m = o.mapping;
    if (!std::isfinite(m.lo) || !std::isfinite(m.hi)) {
        fail(element, fmt::format("opacity range [{}, {}] is not finite", m.lo, m.hi));
    }
    if (!unit_interval(m.opacity_lo) || !unit_interval(m.opacity_hi)) {
        fail(element,
             fmt::format("opacity ramp {} … {} is outside [0, 1]", m.opacity_lo, m.opacity_hi));
    }
}

void check_particles(const ParticleBatch& b, const std::string& element) {
    const std::size_t n = b.size();
    check_count(element, "particles", n);
    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec4& s = b.spheres[i];
        if (!finite(glm::vec3(s))) {
            fail(element, fmt::format("position of particle {} is not finite", i));
        }
        if (!(s.w > 0.0f) || !std::isfinite(s.w)) {
            fail(element,
                 fmt::format("radius of particle {} is {} (must be > 0 and finite)", i, s.w));
        }
    }
    if (!b.ids.empty() && b.ids.size() != n) {
        fail(element, fmt::format("{} IDs for {} particles", b.ids.size(), n));
    }
    check_coloring(element, b.coloring, n, "particle");
    check_opacity(element, b.opacity, n);
}

void check_mesh(const TriangleMesh& m, const std::string& element) {
    check_count(element, "triangles", m.triangles.size());
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
        if (!finite(m.vertices[i])) {
            fail(element, fmt::format("vertex {} is not finite", i));
        }
    }
    const std::size_t nv = m.vertices.size();
    for (std::size_t i = 0; i < m.triangles.size(); ++i) {
        const glm::uvec3& t = m.triangles[i];
        if (t.x >= nv || t.y >= nv || t.z >= nv) {
            fail(element, fmt::format("triangle {} ({}, {}, {}) indexes past the {} vertices", i,
                                      t.x, t.y, t.z, nv));
        }
    }
    check_coloring(element, m.coloring, m.triangles.size(), "triangle");
    if (!m.vertex_scalar.empty()) {
        if (m.vertex_scalar.size() != nv) {
            fail(element, fmt::format("{} vertex scalar values for {} vertices",
                                      m.vertex_scalar.size(), nv));
        }
        if (!m.coloring.colors.empty() || !m.coloring.scalar.empty()) {
            fail(element, "both per-vertex scalars and per-triangle colouring are given; use one");
        }
        check_mapping(element, m.coloring.mapping);
    }
    if (!unit_interval(m.opacity)) {
        fail(element, fmt::format("opacity {} is outside [0, 1]", m.opacity));
    }
}

void check_tubes(const TubeSet& t, const std::string& element) {
    check_count(element, "points", t.points.size());
    if (!(t.radius > 0.0f) || !std::isfinite(t.radius)) {
        fail(element, fmt::format("radius is {} (must be > 0 and finite)", t.radius));
    }
    for (std::size_t i = 0; i < t.points.size(); ++i) {
        if (!finite(t.points[i])) {
            fail(element, fmt::format("point {} is not finite", i));
        }
    }
    if (t.line_starts.empty()) {
        if (!t.points.empty()) {
            fail(element, fmt::format("{} points but no line_starts (needs lines + 1 entries)",
                                      t.points.size()));
        }
    } else {
        if (t.line_starts.front() != 0) {
            fail(element, fmt::format("line_starts begins at {}, not 0", t.line_starts.front()));
        }
        for (std::size_t i = 1; i < t.line_starts.size(); ++i) {
            if (t.line_starts[i] < t.line_starts[i - 1]) {
                fail(element, fmt::format("line_starts decreases at entry {} ({} after {})", i,
                                          t.line_starts[i], t.line_starts[i - 1]));
            }
        }
        if (t.line_starts.back() != t.points.size()) {
            fail(element, fmt::format("line_starts ends at {}, not at the point count {}",
                                      t.line_starts.back(), t.points.size()));
        }
    }
    check_coloring(element, t.coloring, t.points.size(), "point");
}

}  // namespace

void ParticleBatch::validate() const {
    check_particles(*this, label("particle batch", {}, name));
}
void TriangleMesh::validate() const {
    check_mesh(*this, label("mesh", {}, name));
}
void TubeSet::validate() const {
    check_tubes(*this, label("tube set", {}, name));
}

void Scene::validate() const {
    for (std::size_t i = 0; i < particles.size(); ++i) {
        check_particles(particles[i], label("particle batch", i, particles[i].name));
    }
    for (std::size_t i = 0; i < meshes.size(); ++i) {
        check_mesh(meshes[i], label("mesh", i, meshes[i].name));
    }
    for (std::size_t i = 0; i < tubes.size(); ++i) {
        check_tubes(tubes[i], label("tube set", i, tubes[i].name));
    }
    if (!finite(background)) {
        fail("scene", "background colour is not finite");
    }
}

Bounds Scene::bounds() const {
    Bounds b;
    for (const auto& batch : particles) {
        for (const glm::vec4& s : batch.spheres) {
            b.extend(glm::vec3(s), s.w);
        }
    }
    for (const auto& mesh : meshes) {
        for (const glm::vec3& v : mesh.vertices) {
            b.extend(v);
        }
    }
    for (const auto& set : tubes) {
        for (const glm::vec3& p : set.points) {
            b.extend(p, set.radius);
        }
    }
    return b;
}

}  // namespace granary::render
