// The Embree backend against geometry and shading computed independently here, in double
// precision from the conventions in backends/README.md.
#include "backends/embree/embree_renderer.h"

#include "core/error.h"
#include "scene/colormap.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <glm/vec2.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <optional>
#include <vector>

namespace granary::render {
namespace {

constexpr int kSize = 128;

// ---- Independent camera and geometry (double precision) ----

struct DFrame {
    glm::dvec3 eye, forward, right, up;
    double half_width, half_height;
    bool perspective;
};

DFrame dframe(const Camera& c, int w, int h) {
    DFrame f{};
    f.eye = glm::dvec3(c.eye);
    f.forward = glm::normalize(glm::dvec3(c.look_at) - f.eye);
    f.right = glm::normalize(glm::cross(f.forward, glm::dvec3(c.up)));
    f.up = glm::cross(f.right, f.forward);
    f.perspective = c.projection == Projection::perspective;
    f.half_height = f.perspective ? std::tan(glm::radians(double{c.fov_y_degrees}) / 2)
                                  : double{c.ortho_height} / 2;
    f.half_width = f.half_height * w / h;
    return f;
}

struct DRay {
    glm::dvec3 origin, dir;
};

DRay dray(const DFrame& f, int w, int h, double px, double py) {
    const double nx = 2 * px / w - 1;
    const double ny = 1 - 2 * py / h;
    const glm::dvec3 offset = nx * f.half_width * f.right + ny * f.half_height * f.up;
    if (f.perspective) {
        return {f.eye, glm::normalize(f.forward + offset)};
    }
    return {f.eye + offset, f.forward};
}

DRay pixel_ray(const DFrame& f, int w, int h, int x, int y) {
    return dray(f, w, h, x + 0.5, y + 0.5);
}

// Nearest t > 0 where the ray meets the sphere (the quadratic in t).
std::optional<double> hit_sphere(const DRay& r, const glm::dvec3& c, double radius) {
    const glm::dvec3 oc = r.origin - c;
    const double b = glm::dot(r.dir, oc);
    const double disc = b * b - (glm::dot(oc, oc) - radius * radius);
    if (disc < 0) {
        return std::nullopt;
    }
    const double s = std::sqrt(disc);
    if (-b - s > 0) {
        return -b - s;
    }
    if (-b + s > 0) {
        return -b + s;
    }
    return std::nullopt;
}

// Pixel containing the projection of p.
glm::ivec2 pixel_of(const DFrame& f, int w, int h, const glm::dvec3& p) {
    const glm::dvec3 q = p - f.eye;
    const double z = f.perspective ? glm::dot(q, f.forward) : 1.0;
    const double nx = glm::dot(q, f.right) / (z * f.half_width);
    const double ny = glm::dot(q, f.up) / (z * f.half_height);
    return {static_cast<int>(std::floor((nx + 1) / 2 * w)),
            static_cast<int>(std::floor((1 - ny) / 2 * h))};
}

// The shading formula of backends/README.md, written out again.
glm::dvec3 expected_shade(const glm::dvec3& base, glm::dvec3 n, const glm::dvec3& ray_dir,
                          const DFrame& f, const Lights& l) {
    const glm::dvec3 v = -ray_dir;
    if (glm::dot(n, v) < 0) {
        n = -n;
    }
    const glm::dvec3 lh = -f.forward;
    const glm::dvec3 k(l.key_direction_camera);
    const glm::dvec3 lk = glm::normalize(k.x * f.right + k.y * f.up - k.z * f.forward);
    const auto spec = [&](const glm::dvec3& light) {
        if (glm::dot(n, light) <= 0) {
            return 0.0;
        }
        return std::pow(std::max(0.0, glm::dot(n, glm::normalize(light + v))), double{l.shininess});
    };
    const double diffuse = l.ambient + l.headlight_intensity * std::max(0.0, glm::dot(n, lh)) +
                           l.key_intensity * std::max(0.0, glm::dot(n, lk));
    const double specular =
        l.specular * (l.headlight_intensity * spec(lh) + l.key_intensity * spec(lk));
    return base * diffuse + glm::dvec3(specular);
}

// ---- Scenes and renders ----

Camera ortho_down(float height) {
    Camera c;
    c.projection = Projection::orthographic;
    c.eye = {0, 0, 10};
    c.look_at = {0, 0, 0};
    c.up = {0, 1, 0};
    c.ortho_height = height;
    c.auto_fit = false;
    return c;
}

Camera perspective_view() {
    Camera c;
    c.eye = {1.5f, -9, 3};
    c.look_at = {0, 0, 0};
    c.up = {0, 0, 1};
    c.fov_y_degrees = 35;
    c.auto_fit = false;
    return c;
}

RenderSettings settings(int w = kSize, int h = kSize, Quality q = Quality::interactive) {
    RenderSettings s;
    s.width = w;
    s.height = h;
    s.quality = q;
    return s;
}

Framebuffer render(const Scene& scene, const Camera& camera, const RenderSettings& s) {
    EmbreeRenderer r;
    r.set_scene(scene);
    Framebuffer fb;
    r.render(camera, s, fb);
    return fb;
}

glm::dvec3 rgb_at(const Framebuffer& fb, int x, int y) {
    const std::size_t i = fb.index(x, y);
    return {fb.rgba[4 * i], fb.rgba[4 * i + 1], fb.rgba[4 * i + 2]};
}
float alpha_at(const Framebuffer& fb, int x, int y) {
    return fb.rgba[4 * fb.index(x, y) + 3];
}

void expect_rgb_near(const glm::dvec3& got, const glm::dvec3& want, double tol,
                     const std::string& where) {
    EXPECT_NEAR(got.x, want.x, tol) << where;
    EXPECT_NEAR(got.y, want.y, tol) << where;
    EXPECT_NEAR(got.z, want.z, tol) << where;
}

ParticleBatch batch(std::vector<glm::vec4> spheres) {
    ParticleBatch b;
    b.spheres = std::move(spheres);
    return b;
}

// A square in the plane z from (x0, y0) to (x1, y1): triangles 0 (lower right), 1 (upper left).
void add_quad(TriangleMesh& m, float x0, float y0, float x1, float y1, float z) {
    const auto base = static_cast<unsigned>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}});
    m.triangles.push_back({base, base + 1, base + 2});
    m.triangles.push_back({base, base + 2, base + 3});
}

// ---- (a) coverage ----

TEST(EmbreeRenderer, OrthographicCoverageMatchesDiscArea) {
    Scene scene;
    std::vector<glm::vec4> spheres;
    const float r = 0.2f;
    for (float i = 0; i < 3; ++i) {
        for (float j = 0; j < 3; ++j) {
            spheres.push_back({-0.6f + 0.6f * i, -0.6f + 0.6f * j, 0.3f * (i - j), r});
        }
    }
    scene.particles.push_back(batch(spheres));
    const float height = 2.0f;
    const Framebuffer fb = render(scene, ortho_down(height), settings(256, 256));
    std::size_t covered = 0;
    for (std::size_t i = 0; i < fb.pixel_count(); ++i) {
        covered += fb.covered(i) ? 1 : 0;
    }
    const double pixel_area = std::pow(height / 256.0, 2);
    const double area = std::numbers::pi * r * r * static_cast<double>(spheres.size());
    EXPECT_NEAR(static_cast<double>(covered) * pixel_area / area, 1.0, 0.01);
    EXPECT_GT(fb.scene_diagonal, 0.0f);
}

// ---- (b) depth ----

void check_depths(const Camera& camera, int w, int h) {
    Scene scene;
    const std::vector<glm::vec4> spheres{
        {0, 0, 0, 0.5f}, {1.2f, 0.5f, 0.4f, 0.3f}, {-1.1f, -0.8f, -0.3f, 0.4f}, {0.3f, 2, 1, 0.6f}};
    scene.particles.push_back(batch(spheres));
    const Framebuffer fb = render(scene, camera, settings(w, h));
    const DFrame f = dframe(camera, w, h);
    int checked = 0;
    for (std::size_t s = 0; s < spheres.size(); ++s) {
        const glm::dvec3 c(spheres[s]);
        const glm::ivec2 centre = pixel_of(f, w, h, c);
        for (const glm::ivec2 d : {glm::ivec2(0, 0), glm::ivec2(3, -2), glm::ivec2(-4, 1)}) {
            const glm::ivec2 p = centre + d;
            const DRay ray = pixel_ray(f, w, h, p.x, p.y);
            // The nearest sphere along this ray, found independently.
            std::optional<double> best;
            std::size_t best_sphere = 0;
            for (std::size_t k = 0; k < spheres.size(); ++k) {
                const auto t = hit_sphere(ray, glm::dvec3(spheres[k]), spheres[k].w);
                if (t && (!best || *t < *best)) {
                    best = t;
                    best_sphere = k;
                }
            }
            ASSERT_TRUE(best.has_value());
            const double depth = glm::dot(ray.origin + *best * ray.dir - f.eye, f.forward);
            const std::size_t i = fb.index(p.x, p.y);
            EXPECT_NEAR(fb.depth[i], depth, 1e-5 * depth) << "pixel " << p.x << "," << p.y;
            EXPECT_EQ(fb.id[i], best_sphere);
            EXPECT_EQ(fb.object[i], scene.object_of_particles(0));
            ++checked;
        }
    }
    EXPECT_EQ(checked, 12);
}

TEST(EmbreeRenderer, DepthIsTheAnalyticIntersectionPerspective) {
    check_depths(perspective_view(), 256, 192);
}

TEST(EmbreeRenderer, DepthIsTheAnalyticIntersectionOrthographic) {
    Camera c = perspective_view();
    c.projection = Projection::orthographic;
    c.ortho_height = 5.0f;
    check_depths(c, 192, 256);
}

// ---- (c) IDs ----

TEST(EmbreeRenderer, IdBufferNamesEachSphere) {
    Scene scene;
    ParticleBatch grid;
    for (float j = 0; j < 5; ++j) {
        for (float i = 0; i < 6; ++i) {
            grid.spheres.push_back({-1.0f + 0.4f * i, -0.8f + 0.4f * j, 0, 0.15f});
            grid.ids.push_back(1'000'000'000'000ULL + 7ULL * grid.ids.size());
        }
    }
    scene.particles.push_back(grid);
    scene.particles.push_back(batch({{1.6f, 1.6f, 0, 0.15f}}));  // IDs are indices here
    const Camera camera = ortho_down(4.0f);
    const Framebuffer fb = render(scene, camera, settings());
    const DFrame f = dframe(camera, kSize, kSize);
    for (std::size_t k = 0; k < grid.size(); ++k) {
        const glm::ivec2 p = pixel_of(f, kSize, kSize, glm::dvec3(grid.spheres[k]));
        const std::size_t i = fb.index(p.x, p.y);
        EXPECT_EQ(fb.object[i], scene.object_of_particles(0)) << k;
        EXPECT_EQ(fb.id[i], 1'000'000'000'000ULL + 7 * k) << k;
        EXPECT_EQ(alpha_at(fb, p.x, p.y), 1.0f);
    }
    const glm::ivec2 p = pixel_of(f, kSize, kSize, {1.6, 1.6, 0});
    EXPECT_EQ(fb.object[fb.index(p.x, p.y)], scene.object_of_particles(1));
    EXPECT_EQ(fb.id[fb.index(p.x, p.y)], 0u);
    // Between spheres: background, exactly.
    const glm::ivec2 gap = pixel_of(f, kSize, kSize, {-0.8, -0.6, 0});
    const std::size_t g = fb.index(gap.x, gap.y);
    EXPECT_EQ(fb.object[g], kNoObject);
    EXPECT_EQ(fb.id[g], 0u);
    EXPECT_EQ(fb.depth[g], std::numeric_limits<float>::infinity());
    EXPECT_EQ(rgb_at(fb, gap.x, gap.y), glm::dvec3(scene.background));
    EXPECT_EQ(alpha_at(fb, gap.x, gap.y), 0.0f);
}

// ---- (d) shading ----

void check_head_on(Lights lights) {
    Scene scene;
    scene.lights = lights;
    ParticleBatch b = batch({{0, 0, 0, 1}});
    b.coloring.color = {0.6f, 0.3f, 0.2f};
    scene.particles.push_back(b);
    const float height = 2.5f;
    const Camera camera = ortho_down(height);
    const Framebuffer fb = render(scene, camera, settings());
    const DFrame f = dframe(camera, kSize, kSize);
    // The centre pixel and one near the limb (radius 0.95 in the image).
    const int limb = static_cast<int>((1 + 0.95 / (height / 2)) / 2 * kSize);
    for (const glm::ivec2 p : {glm::ivec2(kSize / 2, kSize / 2), glm::ivec2(limb, kSize / 2)}) {
        const DRay ray = pixel_ray(f, kSize, kSize, p.x, p.y);
        const double x = ray.origin.x;
        const double y = ray.origin.y;
        const glm::dvec3 n(x, y, std::sqrt(1 - x * x - y * y));  // the unit sphere's normal
        const glm::dvec3 want = expected_shade(glm::dvec3(b.coloring.color), n, ray.dir, f, lights);
        expect_rgb_near(rgb_at(fb, p.x, p.y), want, 1e-5, "pixel " + std::to_string(p.x));
        // Head on, N·L is the normal's z and so is N·H.
        const double k = lights.key_intensity * (lights.key_direction_camera.z > 0 ? 1 : 0);
        const double predicted =
            0.6 * (lights.ambient + (lights.headlight_intensity + k) * n.z) +
            lights.specular * (lights.headlight_intensity + k) * std::pow(n.z, lights.shininess);
        EXPECT_NEAR(rgb_at(fb, p.x, p.y).x, predicted, 1e-5);
    }
}

TEST(EmbreeRenderer, HeadOnShadingWithoutKeyLight) {
    Lights l;
    l.key_intensity = 0;
    check_head_on(l);
}

TEST(EmbreeRenderer, HeadOnShadingWithKeyLightAlongTheView) {
    Lights l;
    l.key_direction_camera = {0, 0, 1};
    check_head_on(l);
}

TEST(EmbreeRenderer, PerspectiveShadingWithDefaultLightsAndAColourMap) {
    Scene scene;
    ParticleBatch b = batch({{0.3f, 0.2f, -0.1f, 0.8f}});
    b.coloring.scalar = {2.5f};
    b.coloring.mapping = {"viridis", 2.0f, 4.0f};
    scene.particles.push_back(b);
    const Camera camera = perspective_view();
    const Framebuffer fb = render(scene, camera, settings());
    const DFrame f = dframe(camera, kSize, kSize);
    const glm::dvec3 base(ColorMap::named("viridis").sample_linear(0.25f));
    const glm::dvec3 c(b.spheres[0]);
    const glm::ivec2 centre = pixel_of(f, kSize, kSize, c);
    for (const glm::ivec2 d : {glm::ivec2(0, 0), glm::ivec2(-5, -5), glm::ivec2(6, 2)}) {
        const glm::ivec2 p = centre + d;
        const DRay ray = pixel_ray(f, kSize, kSize, p.x, p.y);
        const auto t = hit_sphere(ray, c, 0.8);
        ASSERT_TRUE(t.has_value());
        const glm::dvec3 n = (ray.origin + *t * ray.dir - c) / 0.8;
        expect_rgb_near(rgb_at(fb, p.x, p.y), expected_shade(base, n, ray.dir, f, scene.lights),
                        2e-5, "pixel " + std::to_string(p.x) + "," + std::to_string(p.y));
    }
}

// ---- (e) meshes and tubes ----

TEST(EmbreeRenderer, VertexScalarsInterpolateThenMapPerPixel) {
    // A linear field s = x + 2y on the plane z = 0, given at the vertices of two large
    // triangles: wherever a pixel's ray meets the plane, the colour is the colour map of the
    // analytic value there (mapping the vertices and interpolating colours would differ inside
    // each triangle, where turbo bends).
    Scene scene;
    TriangleMesh plane;
    add_quad(plane, -3, -3, 3, 3, 0);
    for (const glm::vec3& v : plane.vertices) {
        plane.vertex_scalar.push_back(v.x + 2 * v.y);
    }
    plane.coloring.mapping = {"turbo", -6.0f, 6.0f};
    scene.meshes.push_back(plane);
    const Camera camera = perspective_view();
    const Framebuffer fb = render(scene, camera, settings());
    const DFrame f = dframe(camera, kSize, kSize);
    const ColorMap& turbo = ColorMap::named("turbo");
    int checked = 0;
    for (int y = 50; y < kSize; y += 7) {
        for (int x = 3; x < kSize; x += 9) {
            const DRay ray = pixel_ray(f, kSize, kSize, x, y);
            const double t = -ray.origin.z / ray.dir.z;
            const glm::dvec3 p = ray.origin + t * ray.dir;
            if (t <= 0 || std::abs(p.x) > 2.9 || std::abs(p.y) > 2.9) {
                continue;
            }
            const double value = p.x + 2 * p.y;
            const glm::dvec3 base(turbo.sample_linear(static_cast<float>((value + 6) / 12)));
            expect_rgb_near(rgb_at(fb, x, y),
                            expected_shade(base, {0, 0, 1}, ray.dir, f, scene.lights), 2e-4,
                            "pixel " + std::to_string(x) + "," + std::to_string(y));
            ++checked;
        }
    }
    EXPECT_GT(checked, 40);
}

TEST(EmbreeRenderer, MeshTrianglesAndTubeLinesAreIdentified) {
    Scene scene;
    scene.particles.push_back(batch({{0, -1.5f, 0, 0.2f}}));
    TriangleMesh mesh;
    add_quad(mesh, 0.3f, -1.8f, 1.8f, 1.8f, 0.0f);
    mesh.coloring.colors = {{1, 0, 0}, {0, 1, 0}};
    scene.meshes.push_back(mesh);
    TubeSet tubes;
    tubes.radius = 0.1f;
    tubes.points = {{-1.8f, 1, 0.5f},  {-0.5f, 1, 0.5f},  {-0.5f, 0.4f, 0.5f},  // line 0
                    {-1.8f, -1, 0.2f}, {-1.1f, -1, 0.2f}, {-0.4f, -1, 0.2f}};   // line 1
    tubes.line_starts = {0, 3, 6};
    tubes.coloring.scalar = {0, 0, 0, 0, 0.5f, 1};
    tubes.coloring.mapping = {"greyscale", 0, 1};
    scene.tubes.push_back(tubes);
    const Camera camera = ortho_down(4.0f);
    const Framebuffer fb = render(scene, camera, settings());
    const DFrame f = dframe(camera, kSize, kSize);

    // Triangle 1 (upper left half of the square), depth 10 to the plane z = 0, flat shaded.
    const glm::ivec2 t1 = pixel_of(f, kSize, kSize, {0.6, 1.2, 0});
    const glm::ivec2 t1b = pixel_of(f, kSize, kSize, {0.9, 0.5, 0});
    const glm::ivec2 t0 = pixel_of(f, kSize, kSize, {1.5, -1.2, 0});
    EXPECT_EQ(fb.object[fb.index(t1.x, t1.y)], scene.object_of_mesh(0));
    EXPECT_EQ(fb.id[fb.index(t1.x, t1.y)], 1u);
    EXPECT_EQ(fb.id[fb.index(t0.x, t0.y)], 0u);
    EXPECT_NEAR(fb.depth[fb.index(t1.x, t1.y)], 10.0f, 1e-5f);
    EXPECT_EQ(rgb_at(fb, t1.x, t1.y), rgb_at(fb, t1b.x, t1b.y));
    EXPECT_GT(rgb_at(fb, t1.x, t1.y).y, rgb_at(fb, t1.x, t1.y).x);
    EXPECT_GT(rgb_at(fb, t0.x, t0.y).x, rgb_at(fb, t0.x, t0.y).y);

    // Line 1 of the tubes, seen from above: depth to the top of the tube.
    const glm::ivec2 l1 = pixel_of(f, kSize, kSize, {-1.45, -1.0, 0.2});
    const std::size_t i1 = fb.index(l1.x, l1.y);
    EXPECT_EQ(fb.object[i1], scene.object_of_tubes(0));
    EXPECT_EQ(fb.id[i1], 1u);
    const DRay ray = pixel_ray(f, kSize, kSize, l1.x, l1.y);
    const double off = ray.origin.y + 1.0;
    EXPECT_NEAR(fb.depth[i1], 10.0 - (0.2 + std::sqrt(0.01 - off * off)), 1e-4);
    const glm::ivec2 l0 = pixel_of(f, kSize, kSize, {-0.5, 0.7, 0.5});  // the bend's second leg
    EXPECT_EQ(fb.object[fb.index(l0.x, l0.y)], scene.object_of_tubes(0));
    EXPECT_EQ(fb.id[fb.index(l0.x, l0.y)], 0u);
    // Colour follows the scalar along the line: darker at its start.
    const glm::ivec2 early = pixel_of(f, kSize, kSize, {-1.0, -1.0, 0.2});
    const glm::ivec2 late = pixel_of(f, kSize, kSize, {-0.6, -1.0, 0.2});
    EXPECT_LT(rgb_at(fb, early.x, early.y).x, rgb_at(fb, late.x, late.y).x);

    // And the particle.
    const glm::ivec2 s = pixel_of(f, kSize, kSize, {0, -1.5, 0});
    EXPECT_EQ(fb.object[fb.index(s.x, s.y)], scene.object_of_particles(0));
}

// ---- (f) transparency ----

TEST(EmbreeRenderer, TranslucentSpheresCompositeFrontToBack) {
    Scene scene;
    ParticleBatch glass = batch({{0, 0, 0.5f, 1}, {0, 0, -0.5f, 1}, {2, 2, 0, 0.5f}});
    glass.coloring.colors = {{0.9f, 0.1f, 0.1f}, {0.1f, 0.2f, 0.9f}, {0.2f, 0.9f, 0.2f}};
    glass.opacity.scalar = {0.3f, 0.6f, 0.4f};
    glass.opacity.mapping = {0, 1, 0, 1};
    scene.particles.push_back(glass);
    ParticleBatch solid = batch({{0, 0, -3, 1}});
    solid.coloring.color = {0.8f, 0.8f, 0.7f};
    scene.particles.push_back(solid);
    TriangleMesh panes;  // two translucent panes: each triangle hit is a layer
    add_quad(panes, -2.8f, -2.8f, -1.6f, -1.6f, 1.0f);
    add_quad(panes, -2.8f, -2.8f, -1.6f, -1.6f, 0.0f);
    panes.coloring.color = {0.5f, 0.5f, 0.1f};
    panes.opacity = 0.5f;
    scene.meshes.push_back(panes);
    scene.background = {0.1f, 0.2f, 0.3f};
    const Camera camera = ortho_down(6.0f);
    const Framebuffer fb = render(scene, camera, settings());
    const DFrame f = dframe(camera, kSize, kSize);
    const glm::dvec3 bg(scene.background);

    // Centre: A's front (B's front lies inside A), then B's front, then the opaque sphere.
    const glm::ivec2 p = pixel_of(f, kSize, kSize, {0, 0, 0});
    const DRay ray = pixel_ray(f, kSize, kSize, p.x, p.y);
    const auto shaded = [&](const glm::dvec3& centre, double radius, const glm::vec3& color) {
        const auto t = hit_sphere(ray, centre, radius);
        const glm::dvec3 n = (ray.origin + *t * ray.dir - centre) / radius;
        return expected_shade(glm::dvec3(color), n, ray.dir, f, scene.lights);
    };
    const glm::dvec3 ca = shaded({0, 0, 0.5}, 1, glass.coloring.colors[0]);
    const glm::dvec3 cb = shaded({0, 0, -0.5}, 1, glass.coloring.colors[1]);
    const glm::dvec3 cc = shaded({0, 0, -3}, 1, solid.coloring.color);
    const double a1 = 0.3;
    const double a2 = 0.6;
    const glm::dvec3 want = a1 * ca + (1 - a1) * a2 * cb + (1 - a1) * (1 - a2) * cc;
    expect_rgb_near(rgb_at(fb, p.x, p.y), want, 1e-5, "centre");
    EXPECT_EQ(alpha_at(fb, p.x, p.y), 1.0f);
    const std::size_t i = fb.index(p.x, p.y);
    EXPECT_EQ(fb.object[i], scene.object_of_particles(1));
    EXPECT_EQ(fb.id[i], 0u);
    const double depth_c = 10.0 - (ray.origin + *hit_sphere(ray, {0, 0, -3}, 1) * ray.dir).z;
    EXPECT_NEAR(fb.depth[i], depth_c, 1e-5 * depth_c);

    // A lone translucent sphere: no object, no depth, the background shows through.
    const glm::ivec2 q = pixel_of(f, kSize, kSize, {2, 2, 0});
    const std::size_t j = fb.index(q.x, q.y);
    EXPECT_EQ(fb.object[j], kNoObject);
    EXPECT_EQ(fb.id[j], 0u);
    EXPECT_EQ(fb.depth[j], std::numeric_limits<float>::infinity());
    EXPECT_NEAR(alpha_at(fb, q.x, q.y), 0.4, 1e-6);
    const DRay rq = pixel_ray(f, kSize, kSize, q.x, q.y);
    const auto tq = hit_sphere(rq, {2, 2, 0}, 0.5);
    const glm::dvec3 cq = expected_shade(glm::dvec3(glass.coloring.colors[2]),
                                         (rq.origin + *tq * rq.dir - glm::dvec3(2, 2, 0)) / 0.5,
                                         rq.dir, f, scene.lights);
    expect_rgb_near(rgb_at(fb, q.x, q.y), 0.4 * cq + 0.6 * bg, 1e-5, "lone sphere");

    // Two panes: alpha 1 - 0.5², colour 0.5 c + 0.25 c + 0.25 background.
    const glm::ivec2 m = pixel_of(f, kSize, kSize, {-2.2, -2.2, 0});
    EXPECT_NEAR(alpha_at(fb, m.x, m.y), 0.75, 1e-6);
    EXPECT_EQ(fb.object[fb.index(m.x, m.y)], kNoObject);
    const glm::dvec3 cm = expected_shade(glm::dvec3(panes.coloring.color), {0, 0, 1},
                                         pixel_ray(f, kSize, kSize, m.x, m.y).dir, f, scene.lights);
    expect_rgb_near(rgb_at(fb, m.x, m.y), 0.75 * cm + 0.25 * bg, 1e-5, "panes");
}

TEST(EmbreeRenderer, InvisibleItemsAreSkipped) {
    Scene scene;
    ParticleBatch b = batch({{0, 0, 1, 0.5f}, {0, 0, -1, 0.5f}});
    b.opacity.scalar = {0.0f, 1.0f};
    scene.particles.push_back(b);
    const Framebuffer fb = render(scene, ortho_down(3.0f), settings());
    const std::size_t c = fb.index(kSize / 2, kSize / 2);
    EXPECT_EQ(fb.id[c], 1u);
    const DRay ray =
        pixel_ray(dframe(ortho_down(3.0f), kSize, kSize), kSize, kSize, kSize / 2, kSize / 2);
    EXPECT_NEAR(fb.depth[c], *hit_sphere(ray, {0, 0, -1}, 0.5), 1e-5 * 10);
    EXPECT_EQ(alpha_at(fb, kSize / 2, kSize / 2), 1.0f);
}

// ---- (g) reference quality ----

Scene sphere_on_ground() {
    Scene scene;
    ParticleBatch b = batch({{0, 0, 1, 0.5f}});
    b.coloring.color = {0.7f, 0.4f, 0.3f};
    scene.particles.push_back(b);
    TriangleMesh ground;
    add_quad(ground, -3, -3, 3, 3, 0);
    ground.coloring.color = {0.6f, 0.6f, 0.6f};
    scene.meshes.push_back(ground);
    return scene;
}

TEST(EmbreeRenderer, ReferenceIsDeterministicAndKeepsTheIdBuffer) {
    const Scene scene = sphere_on_ground();
    const Camera camera = ortho_down(6.5f);
    RenderSettings ref = settings(64, 48, Quality::reference);
    ref.samples_per_pixel = 4;
    ref.ao_samples = 2;
    const Framebuffer a = render(scene, camera, ref);
    const Framebuffer b = render(scene, camera, ref);
    Framebuffer c;
    {
        const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
        c = render(scene, camera, ref);
    }
    for (const Framebuffer* other : {&b, static_cast<const Framebuffer*>(&c)}) {
        EXPECT_EQ(std::memcmp(a.rgba.data(), other->rgba.data(), a.rgba.size() * sizeof(float)), 0);
        EXPECT_EQ(a.depth, other->depth);
        EXPECT_EQ(a.object, other->object);
        EXPECT_EQ(a.id, other->id);
    }
    const Framebuffer fast = render(scene, camera, settings(64, 48));
    EXPECT_EQ(a.object, fast.object);
    EXPECT_EQ(a.id, fast.id);
    EXPECT_EQ(a.depth, fast.depth);
    // A different seed changes the noise, not the identities.
    ref.seed = 2;
    const Framebuffer d = render(scene, camera, ref);
    EXPECT_NE(std::memcmp(a.rgba.data(), d.rgba.data(), a.rgba.size() * sizeof(float)), 0);
    EXPECT_EQ(a.id, d.id);
}

TEST(EmbreeRenderer, ReferenceShadowsAndOcclusionDarkenTheGround) {
    const Scene scene = sphere_on_ground();
    const Camera camera = ortho_down(6.5f);
    const DFrame f = dframe(camera, kSize, kSize);
    const glm::dvec3 k(scene.lights.key_direction_camera);
    const glm::dvec3 lk = glm::normalize(k.x * f.right + k.y * f.up - k.z * f.forward);
    // Where the sphere's centre casts its shadow along the key light onto z = 0.
    const glm::dvec3 shadow = glm::dvec3(0, 0, 1) - lk * (1.0 / lk.z);
    const glm::ivec2 ps = pixel_of(f, kSize, kSize, shadow);
    const glm::ivec2 open = pixel_of(f, kSize, kSize, {-2.5, 2.5, 0});
    const glm::ivec2 near = pixel_of(f, kSize, kSize, {-0.6, 0, 0});  // beside the sphere, lit

    RenderSettings ref = settings(kSize, kSize, Quality::reference);
    ref.samples_per_pixel = 1;
    ref.ao_samples = 0;
    const Framebuffer lit = render(scene, camera, settings());
    const Framebuffer shadowed = render(scene, camera, ref);
    EXPECT_EQ(lit.object[lit.index(ps.x, ps.y)], scene.object_of_mesh(0));
    // In shadow only ambient and headlight remain (N = L_h = V = up).
    Lights no_key = scene.lights;
    no_key.key_intensity = 0;
    const glm::dvec3 want = expected_shade({0.6, 0.6, 0.6}, {0, 0, 1}, f.forward, f, no_key);
    expect_rgb_near(rgb_at(shadowed, ps.x, ps.y), want, 1e-5, "shadow");
    EXPECT_LT(rgb_at(shadowed, ps.x, ps.y).x, 0.8 * rgb_at(lit, ps.x, ps.y).x);
    expect_rgb_near(rgb_at(shadowed, open.x, open.y), rgb_at(lit, open.x, open.y), 1e-6, "open");
    expect_rgb_near(rgb_at(shadowed, near.x, near.y), rgb_at(lit, near.x, near.y), 1e-6, "near");

    // A translucent occluder lets 1 - a of the key light through, counted once although the
    // shadow ray crosses the sphere's surface twice.
    Scene glass = sphere_on_ground();
    glass.particles[0].opacity.opacity = 0.25f;
    Lights dimmed = scene.lights;
    dimmed.key_intensity *= 0.75f;
    const glm::dvec3 lk_ground = expected_shade({0.6, 0.6, 0.6}, {0, 0, 1}, f.forward, f, dimmed);
    expect_rgb_near(rgb_at(render(glass, camera, ref), ps.x, ps.y), lk_ground, 1e-5,
                    "translucent shadow");

    // Ambient occlusion reaches the sphere from beside it, not the open ground.
    ref.samples_per_pixel = 4;
    ref.ao_samples = 16;
    ref.ao_distance = 0.2f;
    const Framebuffer ao = render(scene, camera, ref);
    EXPECT_LT(rgb_at(ao, near.x, near.y).x, rgb_at(lit, near.x, near.y).x - 0.005);
    expect_rgb_near(rgb_at(ao, open.x, open.y), rgb_at(lit, open.x, open.y), 1e-6, "open, AO");
}

// ---- interface behaviour ----

TEST(EmbreeRenderer, PacketAndSingleRaysGiveTheSameImage) {
    Scene scene = sphere_on_ground();
    scene.particles[0].opacity.opacity = 0.5f;
    RenderSettings s = settings(70, 37);  // tiles and packets cut by the image edge
    s.mode = "packets";
    const Framebuffer a = render(scene, perspective_view(), s);
    s.mode = "single";
    const Framebuffer b = render(scene, perspective_view(), s);
    // Packet and single-ray kernels may round a hit distance differently in the last bit.
    ASSERT_EQ(a.rgba.size(), b.rgba.size());
    for (std::size_t i = 0; i < a.rgba.size(); ++i) {
        ASSERT_NEAR(a.rgba[i], b.rgba[i], 1e-5f) << i;
    }
    for (std::size_t i = 0; i < a.depth.size(); ++i) {
        if (std::isinf(a.depth[i]) || std::isinf(b.depth[i])) {
            ASSERT_EQ(a.depth[i], b.depth[i]) << i;
        } else {
            ASSERT_NEAR(a.depth[i], b.depth[i], 1e-5f * a.depth[i]) << i;
        }
    }
    EXPECT_EQ(a.object, b.object);
    EXPECT_EQ(a.id, b.id);
    s.mode = "bogus";
    EXPECT_THROW(render(scene, perspective_view(), s), ValueError);
}

TEST(EmbreeRenderer, EmptySceneIsBackground) {
    Scene scene;
    scene.background = {0.25f, 0.5f, 1.0f};
    scene.particles.push_back(ParticleBatch{});
    scene.meshes.push_back(TriangleMesh{});
    scene.tubes.push_back(TubeSet{});
    for (const Quality q : {Quality::interactive, Quality::reference}) {
        const Framebuffer fb = render(scene, perspective_view(), settings(33, 17, q));
        ASSERT_EQ(fb.pixel_count(), 33u * 17u);
        for (std::size_t i = 0; i < fb.pixel_count(); ++i) {
            ASSERT_EQ(fb.rgba[4 * i], 0.25f);
            ASSERT_EQ(fb.rgba[4 * i + 1], 0.5f);
            ASSERT_EQ(fb.rgba[4 * i + 2], 1.0f);
            ASSERT_EQ(fb.rgba[4 * i + 3], 0.0f);
            ASSERT_EQ(fb.object[i], kNoObject);
        }
        EXPECT_EQ(fb.scene_diagonal, 0.0f);
    }
}

TEST(EmbreeRenderer, RefusesInvalidScenesAndCallsOutOfOrder) {
    EmbreeRenderer r;
    Framebuffer fb;
    EXPECT_THROW(r.render(perspective_view(), settings(), fb), Error);
    Scene bad;
    bad.particles.push_back(batch({{0, 0, 0, -1}}));
    EXPECT_THROW(r.set_scene(bad), ValueError);
    const Scene good = sphere_on_ground();
    r.set_scene(good);
    RenderSettings s = settings();
    s.samples_per_pixel = 0;
    s.quality = Quality::reference;
    EXPECT_THROW(r.render(perspective_view(), s, fb), ValueError);
    EXPECT_EQ(r.name(), "embree");
    EXPECT_TRUE(r.capabilities().transparency);
}

}  // namespace
}  // namespace granary::render
