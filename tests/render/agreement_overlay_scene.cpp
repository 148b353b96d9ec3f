// The seventh agreement scene, for continuum overlays: a tilted slice plane whose colour comes
// from per-vertex scalars (interpolated over each triangle, mapped per pixel), contour lines on
// it and streamlines above it as tubes (one colour; a per-point scalar), a closed surface as an
// iso-surface stands for, and a few particles. The slice's triangles are large and its field
// varies fast across them, so a backend that mapped per vertex and interpolated colours, or
// interpolated without perspective correction, would show.
#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>

#include "tests/render/agreement_scenes.h"

namespace granary::testing {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

float slice_height(float x) {
    return 0.3f + 0.2f * x;
}

float slice_field(float x, float y) {
    return std::sin(3.0f * x) * std::cos(4.0f * y);
}

// nu × nv quads over [-0.6, 0.6] × [-0.45, 0.45] on the plane z = slice_height(x).
render::TriangleMesh slice_mesh(int nu, int nv) {
    render::TriangleMesh m;
    m.name = "slice";
    for (int j = 0; j <= nv; ++j) {
        for (int i = 0; i <= nu; ++i) {
            const float x = -0.6f + 1.2f * static_cast<float>(i) / static_cast<float>(nu);
            const float y = -0.45f + 0.9f * static_cast<float>(j) / static_cast<float>(nv);
            m.vertices.emplace_back(x, y, slice_height(x));
            m.vertex_scalar.push_back(slice_field(x, y));
        }
    }
    const auto at = [&](int i, int j) { return static_cast<std::uint32_t>(j * (nu + 1) + i); };
    for (int j = 0; j < nv; ++j) {
        for (int i = 0; i < nu; ++i) {
            m.triangles.emplace_back(at(i, j), at(i + 1, j), at(i + 1, j + 1));
            m.triangles.emplace_back(at(i, j), at(i + 1, j + 1), at(i, j + 1));
        }
    }
    m.coloring.mapping = {"turbo", -1.0f, 1.0f};
    return m;
}

// Circles lying just above the slice, as contour lines do.
render::TubeSet contour_tubes() {
    render::TubeSet t;
    t.name = "contours";
    t.radius = 0.008f;
    t.coloring.color = {0.05f, 0.05f, 0.05f};
    for (const float r : {0.15f, 0.3f}) {
        t.line_starts.push_back(static_cast<std::uint32_t>(t.points.size()));
        for (int k = 0; k <= 48; ++k) {
            const float a = 2.0f * kPi * static_cast<float>(k) / 48.0f;
            const float x = r * std::cos(a);
            t.points.emplace_back(x, r * std::sin(a), slice_height(x) + 0.012f);
        }
    }
    t.line_starts.push_back(static_cast<std::uint32_t>(t.points.size()));
    return t;
}

// Rising helices coloured by a per-point speed, as streamlines are.
render::TubeSet stream_tubes() {
    render::TubeSet t;
    t.name = "streamlines";
    t.radius = 0.012f;
    t.coloring.mapping = {"plasma", 0.0f, 1.0f};
    for (int line = 0; line < 3; ++line) {
        t.line_starts.push_back(static_cast<std::uint32_t>(t.points.size()));
        const float cx = -0.35f + 0.35f * static_cast<float>(line);
        for (int k = 0; k <= 40; ++k) {
            const float s = static_cast<float>(k) / 40.0f;
            const float a = 4.0f * kPi * s;
            t.points.emplace_back(cx + 0.08f * std::cos(a), 0.3f + 0.08f * std::sin(a),
                                  0.25f + 0.5f * s);
            t.coloring.scalar.push_back(s);
        }
    }
    t.line_starts.push_back(static_cast<std::uint32_t>(t.points.size()));
    return t;
}

// A closed UV sphere, as the iso-surface of a radial field is.
render::TriangleMesh blob(const glm::vec3& centre, float radius, int rings, int sectors) {
    render::TriangleMesh m;
    m.name = "isosurface";
    for (int r = 0; r <= rings; ++r) {
        const float polar = kPi * static_cast<float>(r) / static_cast<float>(rings);
        for (int s = 0; s < sectors; ++s) {
            const float az = 2.0f * kPi * static_cast<float>(s) / static_cast<float>(sectors);
            m.vertices.push_back(centre + radius * glm::vec3(std::sin(polar) * std::cos(az),
                                                             std::sin(polar) * std::sin(az),
                                                             std::cos(polar)));
        }
    }
    const auto at = [&](int r, int s) {
        return static_cast<std::uint32_t>(r * sectors + (s % sectors));
    };
    for (int r = 0; r < rings; ++r) {
        for (int s = 0; s < sectors; ++s) {
            m.triangles.emplace_back(at(r, s), at(r + 1, s), at(r + 1, s + 1));
            m.triangles.emplace_back(at(r, s), at(r + 1, s + 1), at(r, s + 1));
        }
    }
    m.coloring.color = {0.85f, 0.55f, 0.3f};
    return m;
}

}  // namespace

AgreementScene continuum_overlay_scene() {
    render::Scene scene;
    render::ParticleBatch b;
    b.name = "particles";
    for (int i = 0; i < 40; ++i) {
        const float a = 2.0f * kPi * static_cast<float>(i) / 40.0f;
        b.spheres.emplace_back(0.5f * std::cos(a), -0.3f + 0.1f * std::sin(3.0f * a), 0.2f, 0.03f);
        b.coloring.scalar.push_back(static_cast<float>(i));
    }
    b.coloring.mapping = {"viridis", 0.0f, 39.0f};
    scene.particles.push_back(std::move(b));
    scene.meshes.push_back(slice_mesh(6, 4));
    scene.meshes.push_back(blob({-0.3f, -0.1f, 0.55f}, 0.12f, 10, 16));
    scene.tubes.push_back(contour_tubes());
    scene.tubes.push_back(stream_tubes());
    scene.background = {0.95f, 0.95f, 0.97f};

    AgreementScene s;
    s.name = "continuum-overlay";
    s.width = 260;
    s.height = 190;
    render::Camera c;
    c.look_at = glm::vec3(0.0f);
    c.eye = glm::normalize(glm::vec3(0.45f, -1.0f, 0.9f));
    c.up = {0.0f, 0.0f, 1.0f};
    c.auto_fit = true;
    c = render::fit_camera(c, scene.bounds(), s.width, s.height);
    c.eye = c.look_at + 0.75f * (c.eye - c.look_at);
    c.auto_fit = false;
    scene.camera = c;
    s.camera = c;
    s.scene = std::move(scene);
    return s;
}

}  // namespace granary::testing
