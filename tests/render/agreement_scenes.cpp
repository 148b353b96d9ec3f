#include "tests/render/agreement_scenes.h"

#include <fmt/format.h>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <span>

#include "backends/shading.h"
#include "core/error.h"
#include "formats/image/png_image.h"
#include "tools/generate/dem_case.h"
#include "tools/generate/mesh_builder.h"
#include "tools/generate/random.h"

namespace granary::testing {

namespace {

using generate::Random;
using glm::dvec3;
using render::Camera;
using render::Framebuffer;
using render::Scene;

constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- Building the scenes ----

// IDs that use all 64 bits (a multiplication by an odd constant is a bijection mod 2^64), so
// that a backend that keeps only 32 bits, or goes through a float, shows up.
std::uint64_t wide_id(std::size_t k) {
    return 0x8000000000000000ull ^ (static_cast<std::uint64_t>(k + 1) * 0x9E3779B97F4A7C15ull);
}

glm::vec3 to_float(const dvec3& p) {
    return {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)};
}

glm::vec4 sphere(const dvec3& c, double r) {
    return {to_float(c), static_cast<float>(r)};
}

render::TriangleMesh mesh_from_surface(const generate::Surface& s, const glm::vec3& color,
                                       float opacity = 1.0f) {
    render::TriangleMesh m;
    m.name = s.name;
    m.vertices.reserve(s.nodes.size());
    for (const dvec3& p : s.nodes) {
        m.vertices.push_back(to_float(p));
    }
    const auto& c = s.connectivity;
    auto node = [&](std::size_t k) { return static_cast<std::uint32_t>(c[k]); };
    if (s.type == ensight::ElementType::tria3) {
        for (std::size_t k = 0; k + 2 < c.size(); k += 3) {
            m.triangles.emplace_back(node(k), node(k + 1), node(k + 2));
        }
    } else if (s.type == ensight::ElementType::quad4) {
        // Two triangles per quad, split along the diagonal from its first node.
        for (std::size_t k = 0; k + 3 < c.size(); k += 4) {
            m.triangles.emplace_back(node(k), node(k + 1), node(k + 2));
            m.triangles.emplace_back(node(k), node(k + 2), node(k + 3));
        }
    } else {
        throw ValueError(fmt::format("surface '{}': cannot triangulate {} elements", s.name,
                                     ensight::keyword(s.type)));
    }
    m.coloring.color = color;
    m.opacity = opacity;
    return m;
}

// A flat rectangle of nu x nv quads (as triangles) from `corner` along `du` and `dv`.
render::TriangleMesh plate(std::string name, const dvec3& corner, const dvec3& du, const dvec3& dv,
                           int nu, int nv, const glm::vec3& color, float opacity = 1.0f) {
    const auto s = generate::quad_grid(
        std::move(name), nu, nv, [&](double u, double v) { return corner + u * du + v * dv; });
    return mesh_from_surface(s, color, opacity);
}

// An axis-aligned box of 12 triangles.
render::TriangleMesh box(std::string name, const dvec3& lo, const dvec3& hi,
                         const glm::vec3& color) {
    render::TriangleMesh m;
    m.name = std::move(name);
    for (int k = 0; k < 8; ++k) {
        m.vertices.push_back(to_float(
            {(k & 1) != 0 ? hi.x : lo.x, (k & 2) != 0 ? hi.y : lo.y, (k & 4) != 0 ? hi.z : lo.z}));
    }
    const std::uint32_t faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                       {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& f : faces) {
        m.triangles.emplace_back(f[0], f[1], f[2]);
        m.triangles.emplace_back(f[0], f[2], f[3]);
    }
    m.coloring.color = color;
    return m;
}

// fit_camera's view, then closer by `zoom` (< 1): the bounding sphere it fits leaves a wide
// margin around a flat or box-like scene.
Camera fitted(const Scene& scene, render::Projection projection, const dvec3& towards_eye,
              double zoom, int w, int h) {
    Camera c;
    c.projection = projection;
    c.look_at = glm::vec3(0.0f);
    c.eye = to_float(glm::normalize(towards_eye));
    c.up = {0.0f, 0.0f, 1.0f};
    c.fov_y_degrees = 30.0f;
    c.auto_fit = true;
    c = render::fit_camera(c, scene.bounds(), w, h);
    if (projection == render::Projection::perspective) {
        c.eye = c.look_at + static_cast<float>(zoom) * (c.eye - c.look_at);
    } else {
        c.ortho_height *= static_cast<float>(zoom);
    }
    c.auto_fit = false;  // fitted once: used as given from here on
    return c;
}

AgreementScene finish(std::string name, Scene scene, int w, int h, render::Projection projection,
                      const dvec3& towards_eye, double zoom) {
    AgreementScene s;
    s.name = std::move(name);
    s.camera = fitted(scene, projection, towards_eye, zoom, w, h);
    scene.camera = s.camera;
    s.scene = std::move(scene);
    s.width = w;
    s.height = h;
    return s;
}

// (1) The generated ribbon blender at one instant: speed through viridis, opaque surfaces.
AgreementScene ribbon_blender() {
    const auto dem = generate::make_case("ribbon-blender", {5000, 7});
    const double t = 1.3;  // the ribbons stand at an angle that cuts the bed
    const generate::ParticleState state = dem->particles(t);
    Scene scene;
    render::ParticleBatch b;
    b.name = "particles";
    float slowest = std::numeric_limits<float>::infinity(), fastest = 0.0f;
    for (std::size_t i = 0; i < state.size(); ++i) {
        b.spheres.push_back(sphere(state.position[i], state.radius[i]));
        b.ids.push_back(static_cast<std::uint64_t>(state.id[i]));
        const auto speed = static_cast<float>(glm::length(state.velocity[i]));
        b.coloring.scalar.push_back(speed);
        slowest = std::min(slowest, speed);
        fastest = std::max(fastest, speed);
    }
    b.coloring.mapping = {"viridis", slowest, fastest};
    scene.particles.push_back(std::move(b));
    const glm::vec3 colors[] = {
        {0.55f, 0.56f, 0.6f}, {0.8f, 0.35f, 0.2f}, {0.2f, 0.45f, 0.8f}, {0.35f, 0.35f, 0.35f}};
    std::size_t k = 0;
    for (const auto& s : dem->surfaces(t)) {
        scene.meshes.push_back(mesh_from_surface(s, colors[k++ % 4]));
    }
    scene.background = {0.9f, 0.92f, 0.95f};

    // From above, at the bed's centre, near enough that the trough's length spans the view and
    // a sphere is about 3 pixels across.
    render::Bounds bed;
    for (const glm::vec4& p : scene.particles[0].spheres) {
        bed.extend(glm::vec3(p), p.w);
    }
    AgreementScene s;
    s.name = "ribbon-blender";
    s.width = 256;
    s.height = 192;
    s.camera.projection = render::Projection::perspective;
    s.camera.look_at = bed.center();
    s.camera.eye = bed.center() + 0.7f * glm::normalize(glm::vec3(0.3f, -0.45f, 1.0f));
    s.camera.up = {0.0f, 0.0f, 1.0f};
    s.camera.fov_y_degrees = 30.0f;
    s.camera.auto_fit = false;
    scene.camera = s.camera;
    s.scene = std::move(scene);
    return s;
}

// (2) Spheres that interpenetrate a lot: random centres, radii near the mean spacing.
AgreementScene dense_overlap() {
    Random random(11);
    Scene scene;
    render::ParticleBatch b;
    b.name = "dense";
    for (std::size_t i = 0; i < 1000; ++i) {
        const dvec3 c{random.uniform(-0.5, 0.5), random.uniform(-0.5, 0.5),
                      random.uniform(-0.5, 0.5)};
        b.spheres.push_back(sphere(c, random.uniform(0.03, 0.06)));
        b.ids.push_back(wide_id(i));
        const auto r = static_cast<float>(random.uniform(0.1, 1.0));
        const auto g = static_cast<float>(random.uniform(0.1, 1.0));
        b.coloring.colors.emplace_back(r, g, 1.1f - 0.5f * (r + g));
    }
    scene.particles.push_back(std::move(b));
    scene.background = {0.02f, 0.02f, 0.03f};
    return finish("dense-overlap", std::move(scene), 192, 144, render::Projection::perspective,
                  {1.0, -1.3, 0.8}, 0.8);
}

// (3) A tilted plane and a box of triangles through a slab of spheres.
AgreementScene spheres_cut_mesh() {
    Random random(23);
    Scene scene;
    render::ParticleBatch b;
    b.name = "slab";
    for (std::size_t i = 0; i < 900; ++i) {
        const dvec3 c{random.uniform(-0.5, 0.5), random.uniform(-0.5, 0.5),
                      random.uniform(-0.09, 0.09)};
        b.spheres.push_back(sphere(c, random.uniform(0.02, 0.045)));
        b.ids.push_back(wide_id(i + 5000));
        b.coloring.scalar.push_back(static_cast<float>(c.z));
    }
    b.coloring.mapping = {"coolwarm", -0.09f, 0.09f};
    scene.particles.push_back(std::move(b));
    // z = 0.04 x - 0.03 y: through the middle of the slab, so it cuts most spheres it meets.
    render::TriangleMesh plane = plate("plane", {-0.6, -0.6, -0.006}, {1.2, 0.0, 0.048},
                                       {0.0, 1.2, -0.036}, 16, 16, {0.7f, 0.7f, 0.7f});
    for (std::size_t i = 0; i < plane.triangles.size(); ++i) {
        plane.coloring.scalar.push_back(static_cast<float>(i % 7));
    }
    plane.coloring.mapping = {"turbo", 0.0f, 6.0f};
    scene.meshes.push_back(std::move(plane));
    scene.meshes.push_back(
        box("box", {0.05, -0.35, -0.08}, {0.35, -0.05, 0.05}, {0.9f, 0.8f, 0.3f}));
    scene.background = {1.0f, 1.0f, 1.0f};
    return finish("spheres-cut-mesh", std::move(scene), 224, 168, render::Projection::perspective,
                  {0.4, -1.0, 0.75}, 0.62);
}

// (4) A perspective close-up: a few spheres filling the view, the largest about 170 pixels
// across, others cut by the image border, off-axis, interpenetrating, and a floor they cut.
AgreementScene perspective_close_up() {
    Scene scene;
    render::ParticleBatch b;
    b.name = "close";
    const glm::vec4 spheres[] = {
        {0.0f, 0.0f, 0.0f, 1.15f},      // the big one, at the look-at point
        {0.95f, -0.75f, 0.5f, 0.45f},   // interpenetrates the big one
        {-1.3f, -0.2f, -0.3f, 0.55f},   // left, interpenetrates the big one
        {-1.05f, -1.0f, 0.7f, 0.35f},   // at the left border, cut by it
        {1.55f, -0.4f, -0.65f, 0.4f},   // right, down
        {0.35f, -1.6f, -0.45f, 0.25f},  // in front, close to the camera
        {1.7f, 0.6f, 0.9f, 0.5f},       // behind right
        {-0.6f, 1.2f, 0.9f, 0.6f},      // behind left, interpenetrates the big one
        {1.0f, 0.3f, -1.0f, 0.4f},      // cuts the floor and the big one
        {-0.9f, -1.1f, -0.95f, 0.3f},   // cuts the floor, in front
    };
    std::size_t k = 0;
    for (const glm::vec4& s : spheres) {
        b.spheres.push_back(s);
        b.ids.push_back(wide_id(k + 9000));
        b.coloring.scalar.push_back(static_cast<float>(k++));
    }
    b.coloring.mapping = {"plasma", 0.0f, 9.0f};
    scene.particles.push_back(std::move(b));
    scene.meshes.push_back(plate("floor", {-4.0, -4.0, -1.2}, {8.0, 0.0, 0.0}, {0.0, 8.0, 0.0}, 8,
                                 8, {0.6f, 0.65f, 0.55f}));
    scene.background = {0.85f, 0.9f, 1.0f};

    AgreementScene s;
    s.name = "perspective-close-up";
    s.width = 256;
    s.height = 192;
    s.camera.projection = render::Projection::perspective;
    s.camera.eye = {0.5f, -2.7f, 0.7f};
    s.camera.look_at = {0.0f, 0.0f, 0.0f};
    s.camera.up = {0.0f, 0.0f, 1.0f};
    s.camera.fov_y_degrees = 50.0f;
    s.camera.auto_fit = false;
    scene.camera = s.camera;
    s.scene = std::move(scene);
    return s;
}

// (5) An orthographic view of a heap of spheres in an open box.
AgreementScene orthographic() {
    Random random(37);
    Scene scene;
    render::ParticleBatch b;
    b.name = "heap";
    for (std::size_t i = 0; i < 1500; ++i) {
        // A cone of spheres: the radius of the heap shrinks with height.
        const double z = 0.45 * (1.0 - std::cbrt(random.uniform()));
        const double reach = 0.4 * (1.0 - z / 0.45) + 0.02;
        const double angle = 2.0 * std::numbers::pi * random.uniform();
        const double rho = reach * std::sqrt(random.uniform());
        const dvec3 c{rho * std::cos(angle), rho * std::sin(angle), z};
        b.spheres.push_back(sphere(c, random.uniform(0.015, 0.03)));
        b.ids.push_back(wide_id(i + 20000));
        b.coloring.scalar.push_back(static_cast<float>(z));
    }
    b.coloring.mapping = {"viridis", 0.0f, 0.45f};
    scene.particles.push_back(std::move(b));
    // The floor cuts the lowest spheres; the walls stand clear of most of them.
    scene.meshes.push_back(plate("floor", {-0.5, -0.5, 0.005}, {1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, 10,
                                 10, {0.5f, 0.5f, 0.55f}));
    scene.meshes.push_back(plate("back-wall", {-0.5, 0.5, 0.005}, {1.0, 0.0, 0.0}, {0.0, 0.0, 0.3},
                                 10, 3, {0.7f, 0.5f, 0.4f}));
    scene.meshes.push_back(plate("side-wall", {-0.5, -0.5, 0.005}, {0.0, 1.0, 0.0}, {0.0, 0.0, 0.3},
                                 10, 3, {0.4f, 0.5f, 0.7f}));
    scene.background = {0.15f, 0.15f, 0.15f};
    // An odd width and aspect: pixel-centre rounding shows at every edge.
    return finish("orthographic", std::move(scene), 250, 170, render::Projection::orthographic,
                  {1.0, -1.2, 1.1}, 0.8);
}

// (6) Translucency: a jittered lattice of spheres that never touch (so that the exact order of
// translucent layers along every ray is the order of the power distance |c - eye|^2 - r^2),
// opacity by a scalar (10 % invisible, about 65 % translucent up to 0.6, 25 % opaque), over an
// opaque floor and a translucent plate that lies below every sphere (so behind all of them).
AgreementScene transparency() {
    Random random(41);
    Scene scene;
    render::ParticleBatch b;
    b.name = "lattice";
    std::size_t k = 0;
    for (int iz = 0; iz < 4; ++iz) {
        for (int iy = 0; iy < 12; ++iy) {
            for (int ix = 0; ix < 12; ++ix) {
                // Cells of 0.1; centre within 0.008 of the cell's, radius at most 0.04: 0.048
                // from the centre at most, clear of the cell walls.
                const dvec3 c{-0.55 + 0.1 * ix + random.uniform(-0.008, 0.008),
                              -0.55 + 0.1 * iy + random.uniform(-0.008, 0.008),
                              0.1 + 0.1 * iz + random.uniform(-0.008, 0.008)};
                b.spheres.push_back(sphere(c, random.uniform(0.025, 0.04)));
                b.ids.push_back(wide_id(k + 40000));
                // Through the ramp below: 1 is invisible, 2.4 … 4.4 give 0.1 … 0.6, 7 is opaque.
                const double u = random.uniform();
                const double v = u < 0.1 ? 1.0 : u < 0.75 ? random.uniform(2.4, 4.4) : 7.0;
                b.opacity.scalar.push_back(static_cast<float>(v));
                b.coloring.scalar.push_back(static_cast<float>(random.uniform()));
                ++k;
            }
        }
    }
    b.opacity.mapping = {2.0f, 6.0f, 0.0f, 1.0f};
    b.coloring.mapping = {"viridis", 0.0f, 1.0f};
    scene.particles.push_back(std::move(b));
    scene.meshes.push_back(plate("floor", {-0.7, -0.7, 0.0}, {1.4, 0.0, 0.0}, {0.0, 1.4, 0.0}, 10,
                                 10, {0.75f, 0.72f, 0.65f}));
    // Reaches past the floor on +x, so that some rays see only translucent things.
    scene.meshes.push_back(plate("glass", {0.0, -0.6, 0.03}, {0.9, 0.0, 0.0}, {0.0, 1.2, 0.0}, 12,
                                 12, {0.3f, 0.5f, 0.9f}, 0.4f));
    scene.background = {0.25f, 0.3f, 0.35f};
    return finish("transparency", std::move(scene), 240, 180, render::Projection::perspective,
                  {0.5, -1.0, 1.1}, 0.7);
}

struct SceneMaker {
    const char* name;
    AgreementScene (*make)();
};

constexpr SceneMaker kScenes[] = {
    {"ribbon-blender", &ribbon_blender},     {"dense-overlap", &dense_overlap},
    {"spheres-cut-mesh", &spheres_cut_mesh}, {"perspective-close-up", &perspective_close_up},
    {"orthographic", &orthographic},         {"transparency", &transparency},
};

// ---- The harness's own ray cast (double precision, scene/README.md "Camera") ----

struct Frame {
    dvec3 eye, forward, right, up;
    double half_width, half_height;
    bool perspective;
    int width, height;
};

Frame frame_of(const Camera& c, int w, int h) {
    if (w <= 0 || h <= 0) {
        throw ValueError(fmt::format("image size {} x {} must be positive", w, h));
    }
    (void)render::camera_frame(c, w, h);  // refuses a degenerate camera
    Frame f{};
    f.eye = dvec3(c.eye);
    f.forward = glm::normalize(dvec3(c.look_at) - f.eye);
    f.right = glm::normalize(glm::cross(f.forward, dvec3(c.up)));
    f.up = glm::cross(f.right, f.forward);
    f.perspective = c.projection == render::Projection::perspective;
    f.half_height = f.perspective ? std::tan(double{c.fov_y_degrees} * std::numbers::pi / 360.0)
                                  : double{c.ortho_height} / 2.0;
    f.half_width = f.half_height * w / h;
    f.width = w;
    f.height = h;
    return f;
}

struct DRay {
    dvec3 origin, dir;
};

DRay pixel_ray(const Frame& f, int x, int y) {
    const double nx = 2.0 * (x + 0.5) / f.width - 1.0;
    const double ny = 1.0 - 2.0 * (y + 0.5) / f.height;
    const dvec3 offset = nx * f.half_width * f.right + ny * f.half_height * f.up;
    if (f.perspective) {
        return {f.eye, glm::normalize(f.forward + offset)};
    }
    return {f.eye + offset, f.forward};
}

// Camera coordinates: x right, y up, z the depth along the view axis.
dvec3 to_camera(const Frame& f, const dvec3& p) {
    const dvec3 d = p - f.eye;
    return {glm::dot(d, f.right), glm::dot(d, f.up), glm::dot(d, f.forward)};
}

struct PixelRange {
    int x0, x1, y0, y1;
};

// Pixels whose centres may see the convex hull of `points` (camera coordinates), with a pixel
// to spare; every pixel when some point is not in front of a perspective eye.
PixelRange footprint(const Frame& f, std::span<const dvec3> points) {
    const PixelRange all{0, f.width - 1, 0, f.height - 1};
    double lo_x = kInf, hi_x = -kInf, lo_y = kInf, hi_y = -kInf;
    for (const dvec3& p : points) {
        double nx = p.x / f.half_width;
        double ny = p.y / f.half_height;
        if (f.perspective) {
            if (!(p.z > 0.0)) {
                return all;
            }
            nx /= p.z;
            ny /= p.z;
        }
        const double px = (nx + 1.0) * 0.5 * f.width;
        const double py = (1.0 - ny) * 0.5 * f.height;
        lo_x = std::min(lo_x, px);
        hi_x = std::max(hi_x, px);
        lo_y = std::min(lo_y, py);
        hi_y = std::max(hi_y, py);
    }
    // Centre x + 0.5 inside [lo, hi] for x in [ceil(lo - 0.5), floor(hi - 0.5)].
    auto clamp_index = [](double v, int n) {
        return static_cast<int>(std::clamp(v, -1.0, static_cast<double>(n)));
    };
    return {std::max(0, clamp_index(std::ceil(lo_x - 0.5), f.width) - 1),
            std::min(f.width - 1, clamp_index(std::floor(hi_x - 0.5), f.width) + 1),
            std::max(0, clamp_index(std::ceil(lo_y - 0.5), f.height) - 1),
            std::min(f.height - 1, clamp_index(std::floor(hi_y - 0.5), f.height) + 1)};
}

// One drawn item along one ray: a sphere's entry-exit interval or a mesh crossing (t0 == t1).
struct Item {
    double t0, t1;
    float opacity;
    std::uint32_t object;
    std::uint64_t id;
    // Where a flat impostor puts the item along this ray: at the view depth of the sphere's
    // centre, or of its front (centre depth - r); a mesh crossing where it is.
    double flat_centre, flat_front;
};

// The ray's entry and exit of a sphere, clipped to t >= 0; none when it misses or grazes.
bool sphere_interval(const DRay& r, const dvec3& c, double radius, double& t0, double& t1) {
    const dvec3 oc = r.origin - c;
    const double b = glm::dot(r.dir, oc);
    // r^2 minus the squared distance from the centre to the line: no cancellation far away.
    const dvec3 closest = oc - b * r.dir;
    const double disc = radius * radius - glm::dot(closest, closest);
    if (!(disc > 0.0)) {
        return false;
    }
    const double s = std::sqrt(disc);
    t1 = -b + s;
    if (!(t1 > 0.0)) {
        return false;
    }
    t0 = std::max(0.0, -b - s);
    return true;
}

// Moller-Trumbore, both faces.
bool triangle_hit(const DRay& r, const dvec3& a, const dvec3& b, const dvec3& c, double& t) {
    const dvec3 e1 = b - a;
    const dvec3 e2 = c - a;
    const dvec3 p = glm::cross(r.dir, e2);
    const double det = glm::dot(e1, p);
    if (det == 0.0) {
        return false;
    }
    const double inv = 1.0 / det;
    const dvec3 s = r.origin - a;
    const double u = glm::dot(s, p) * inv;
    if (u < 0.0 || u > 1.0) {
        return false;
    }
    const dvec3 q = glm::cross(s, e1);
    const double v = glm::dot(r.dir, q) * inv;
    if (v < 0.0 || u + v > 1.0) {
        return false;
    }
    t = glm::dot(e2, q) * inv;
    return t > 0.0;
}

// Every pixel's items, sorted by entry: splatted per item over its footprint, then grouped by
// pixel (a counting sort), so the cost is the sum of the footprints.
struct PixelItems {
    std::vector<std::size_t> start;  // pixel p's items are items[start[p] .. start[p + 1])
    std::vector<Item> items;
    [[nodiscard]] std::span<const Item> of(std::size_t p) const {
        return std::span<const Item>(items).subspan(start[p], start[p + 1] - start[p]);
    }
};

PixelItems cast_items(const Scene& scene, const Camera& camera, int width, int height) {
    if (!scene.tubes.empty()) {
        throw ValueError("the agreement harness does not trace tube sets");
    }
    const Frame f = frame_of(camera, width, height);
    struct Splat {
        std::size_t pixel;
        Item item;
    };
    std::vector<Splat> splats;
    auto splat = [&](const PixelRange& range, auto&& hit) {
        for (int y = range.y0; y <= range.y1; ++y) {
            for (int x = range.x0; x <= range.x1; ++x) {
                Item item{};
                if (hit(pixel_ray(f, x, y), item)) {
                    splats.push_back({static_cast<std::size_t>(y) * width + x, item});
                }
            }
        }
    };

    for (std::size_t bi = 0; bi < scene.particles.size(); ++bi) {
        const render::ParticleBatch& b = scene.particles[bi];
        const std::uint32_t object = scene.object_of_particles(bi);
        for (std::size_t i = 0; i < b.size(); ++i) {
            const float opacity = render::shading::item_opacity(b.opacity, i);
            const dvec3 c(glm::vec3(b.spheres[i]));
            const double r = b.spheres[i].w;
            const dvec3 cc = to_camera(f, c);
            if (opacity <= 0.0f || cc.z + r <= 0.0) {
                continue;  // not drawn, or wholly behind the eye
            }
            dvec3 corners[8];
            for (int k = 0; k < 8; ++k) {
                corners[k] = cc + r * dvec3((k & 1) != 0 ? 1 : -1, (k & 2) != 0 ? 1 : -1,
                                            (k & 4) != 0 ? 1 : -1);
            }
            const std::uint64_t id = b.id(i);
            splat(footprint(f, corners), [&](const DRay& ray, Item& item) {
                double t0 = 0.0, t1 = 0.0;
                if (!sphere_interval(ray, c, r, t0, t1)) {
                    return false;
                }
                // View depth d lies at t = d / (dir . forward) along the ray (both projections).
                const double per_depth = 1.0 / glm::dot(ray.dir, f.forward);
                item = {t0, t1, opacity, object, id, cc.z * per_depth, (cc.z - r) * per_depth};
                return true;
            });
        }
    }
    for (std::size_t mi = 0; mi < scene.meshes.size(); ++mi) {
        const render::TriangleMesh& m = scene.meshes[mi];
        const std::uint32_t object = scene.object_of_mesh(mi);
        if (m.opacity <= 0.0f) {
            continue;
        }
        for (std::size_t ti = 0; ti < m.triangles.size(); ++ti) {
            const glm::uvec3& tri = m.triangles[ti];
            const dvec3 v[3] = {dvec3(m.vertices[tri.x]), dvec3(m.vertices[tri.y]),
                                dvec3(m.vertices[tri.z])};
            const dvec3 cv[3] = {to_camera(f, v[0]), to_camera(f, v[1]), to_camera(f, v[2])};
            if (cv[0].z <= 0.0 && cv[1].z <= 0.0 && cv[2].z <= 0.0) {
                continue;
            }
            splat(footprint(f, cv), [&](const DRay& ray, Item& item) {
                double t = 0.0;
                if (!triangle_hit(ray, v[0], v[1], v[2], t)) {
                    return false;
                }
                item = {t, t, m.opacity, object, ti, t, t};
                return true;
            });
        }
    }

    const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    PixelItems out;
    out.start.assign(n + 1, 0);
    for (const Splat& s : splats) {
        ++out.start[s.pixel + 1];
    }
    for (std::size_t p = 0; p < n; ++p) {
        out.start[p + 1] += out.start[p];
    }
    out.items.resize(splats.size());
    std::vector<std::size_t> next(out.start.begin(), out.start.end() - 1);
    for (const Splat& s : splats) {
        out.items[next[s.pixel]++] = s.item;
    }
    for (std::size_t p = 0; p < n; ++p) {
        std::sort(out.items.begin() + static_cast<std::ptrdiff_t>(out.start[p]),
                  out.items.begin() + static_cast<std::ptrdiff_t>(out.start[p + 1]),
                  [](const Item& a, const Item& b) { return a.t0 < b.t0; });
    }
    return out;
}

bool opaque(const Item& item) {
    return render::shading::is_opaque(item.opacity);
}

bool ambiguous(std::span<const Item> items) {
    // Behind the exit of the nearest opaque item nothing shows (nor can it overlap anything
    // in front without overlapping that item too).
    double cut = kInf;
    for (const Item& item : items) {
        if (opaque(item)) {
            cut = item.t1;
            break;
        }
    }
    double reach = -kInf;
    for (const Item& item : items) {
        if (item.t0 > cut) {
            break;
        }
        if (item.t0 < reach) {
            return true;
        }
        reach = std::max(reach, item.t1);
    }
    return false;
}

PixelHit first_hit(std::span<const Item> items) {
    // The compositing loop of backends/README.md "Transparency", in float as backends do.
    float alpha = 0.0f;
    int layers = 0;
    for (const Item& item : items) {
        if (layers++ == render::shading::kMaxLayers) {
            break;
        }
        if (opaque(item)) {
            return {item.object, item.id, false};
        }
        alpha += (1.0f - alpha) * item.opacity;
        if (alpha >= render::shading::Composite::kSaturated) {
            return {render::kNoObject, 0, true};
        }
    }
    return {};
}

void check_mask(const std::vector<std::uint8_t>& mask, int width, int height) {
    if (width < 0 || height < 0 ||
        mask.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
        throw ValueError(
            fmt::format("mask of {} values for a {} x {} image", mask.size(), width, height));
    }
}

bool same_hit(const Framebuffer& a, const Framebuffer& b, std::size_t i) {
    return a.object[i] == b.object[i] && (a.object[i] == render::kNoObject || a.id[i] == b.id[i]);
}

bool has_translucency(const Scene& scene) {
    for (const auto& b : scene.particles) {
        const auto& o = b.opacity;
        if (o.scalar.empty() ? o.opacity < 1.0f
                             : std::min(o.mapping.opacity_lo, o.mapping.opacity_hi) < 1.0f) {
            return true;
        }
    }
    return std::any_of(scene.meshes.begin(), scene.meshes.end(),
                       [](const render::TriangleMesh& m) { return m.opacity < 1.0f; });
}

}  // namespace

std::vector<AgreementScene> agreement_scenes() {
    std::vector<AgreementScene> out;
    for (const SceneMaker& m : kScenes) {
        out.push_back(m.make());
    }
    return out;
}

std::vector<std::string> agreement_scene_names() {
    std::vector<std::string> out;
    for (const SceneMaker& m : kScenes) {
        out.emplace_back(m.name);
    }
    return out;
}

AgreementScene agreement_scene(const std::string& name) {
    for (const SceneMaker& m : kScenes) {
        if (name == m.name) {
            return m.make();
        }
    }
    throw ValueError(fmt::format("no agreement scene '{}'; valid: {}", name,
                                 fmt::join(agreement_scene_names(), ", ")));
}

std::vector<std::uint8_t> ambiguous_pixels(const Scene& scene, const Camera& camera, int width,
                                           int height) {
    const PixelItems items = cast_items(scene, camera, width, height);
    std::vector<std::uint8_t> mask(items.start.size() - 1, 0);
    for (std::size_t p = 0; p < mask.size(); ++p) {
        mask[p] = ambiguous(items.of(p)) ? 1 : 0;
    }
    return mask;
}

std::vector<PixelHit> first_opaque_hits(const Scene& scene, const Camera& camera, int width,
                                        int height) {
    const PixelItems items = cast_items(scene, camera, width, height);
    std::vector<PixelHit> out(items.start.size() - 1);
    for (std::size_t p = 0; p < out.size(); ++p) {
        out[p] = first_hit(items.of(p));
    }
    return out;
}

std::vector<PixelHit> impostor_hits(const Scene& scene, const Camera& camera, int width, int height,
                                    ImpostorDepth depth) {
    const PixelItems items = cast_items(scene, camera, width, height);
    std::vector<PixelHit> out(items.start.size() - 1);
    for (std::size_t p = 0; p < out.size(); ++p) {
        double nearest = kInf;
        for (const Item& item : items.of(p)) {
            const double t = depth == ImpostorDepth::centre ? item.flat_centre : item.flat_front;
            if (opaque(item) && t < nearest) {
                nearest = t;
                out[p] = {item.object, item.id, false};
            }
        }
    }
    return out;
}

std::vector<std::uint8_t> dilate(const std::vector<std::uint8_t>& mask, int width, int height,
                                 int radius) {
    check_mask(mask, width, height);
    if (radius < 0) {
        throw ValueError(fmt::format("dilation radius {} is negative", radius));
    }
    std::vector<glm::ivec2> offsets;
    for (int dy = -radius; dy <= radius; ++dy) {
        for (int dx = -radius; dx <= radius; ++dx) {
            if (dx * dx + dy * dy <= radius * radius) {
                offsets.emplace_back(dx, dy);
            }
        }
    }
    std::vector<std::uint8_t> out(mask.size(), 0);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            if (mask[static_cast<std::size_t>(y) * width + x] == 0) {
                continue;
            }
            for (const glm::ivec2& o : offsets) {
                const int u = x + o.x;
                const int v = y + o.y;
                if (u >= 0 && u < width && v >= 0 && v < height) {
                    out[static_cast<std::size_t>(v) * width + u] = 1;
                }
            }
        }
    }
    return out;
}

std::filesystem::path write_comparison_images(const std::filesystem::path& dir,
                                              const std::string& name, const Framebuffer& reference,
                                              const Framebuffer& rendered) {
    std::filesystem::create_directories(dir);
    image::write_png((dir / (name + "-reference.png")).string(), reference);
    image::write_png((dir / (name + "-rendered.png")).string(), rendered);
    // Throws (after the two pictures are written) when the sizes differ.
    const auto diff = render::diff_image_rgb8(reference, rendered);
    image::write_png_rgb8((dir / (name + "-diff.png")).string(), reference.width, reference.height,
                          diff);
    return dir;
}

MaskedIdAgreement masked_id_agreement(const Framebuffer& reference, const Framebuffer& rendered,
                                      const std::vector<std::uint8_t>& mask) {
    const std::size_t n = reference.pixel_count();
    if (rendered.width != reference.width || rendered.height != reference.height ||
        reference.object.size() != n || reference.id.size() != n || rendered.object.size() != n ||
        rendered.id.size() != n) {
        throw ValueError(fmt::format(
            "cannot match IDs of a {} x {} framebuffer ({} objects) with a {} x {} one ({})",
            reference.width, reference.height, reference.object.size(), rendered.width,
            rendered.height, rendered.object.size()));
    }
    check_mask(mask, reference.width, reference.height);
    MaskedIdAgreement out;
    for (std::size_t i = 0; i < n; ++i) {
        if (!reference.covered(i) && !rendered.covered(i)) {
            continue;
        }
        const bool differ = !same_hit(reference, rendered, i);
        if (mask[i] != 0) {
            ++out.covered_inside;
            out.mismatched_inside += differ ? 1 : 0;
        } else {
            ++out.covered_outside;
            out.mismatched_outside += differ ? 1 : 0;
        }
    }
    return out;
}

render::CompareThresholds exact_thresholds(const AgreementScene& scene) {
    render::CompareThresholds t;  // 0.5 % IDs, depth p99 1e-4 of the scene, 35 dB
    if (has_translucency(scene.scene)) {
        t.max_off_5_share = 1.0;  // reported, not required
    }
    return t;
}

std::string AgreementReport::summary() const {
    const auto share = [](std::size_t part, std::size_t whole) {
        return whole == 0 ? 0.0 : 100.0 * static_cast<double>(part) / static_cast<double>(whole);
    };
    return fmt::format(
        "{} {}: id mismatch {:.3f}% ({} of {} covered), depth p99 {:.3g} max {:.3g}, PSNR "
        "{:.2f} dB, off-5 {:.3f}%; outside the mask {:.3f}% ({} of {}), inside {:.3f}% ({} of "
        "{}), {} pixels masked",
        scene, mode, 100.0 * compare.id_mismatch_share, compare.id_mismatch_pixels,
        compare.covered_pixels, compare.depth_error_p99, compare.depth_error_max, compare.psnr_db,
        100.0 * compare.off_5_share, share(masked.mismatched_outside, masked.covered_outside),
        masked.mismatched_outside, masked.covered_outside,
        share(masked.mismatched_inside, masked.covered_inside), masked.mismatched_inside,
        masked.covered_inside, ambiguous);
}

AgreementReport judge_agreement(const AgreementScene& scene, const std::string& mode,
                                const Framebuffer& reference, const Framebuffer& rendered,
                                AgreementLevel level) {
    AgreementReport r;
    r.scene = scene.name;
    r.mode = mode;
    render::CompareThresholds thresholds = exact_thresholds(scene);
    if (level == AgreementLevel::impostor) {
        // Measured and reported only: impostors differ in depth and shading by design.
        thresholds = {1.0, kInf, -kInf, 1.0};
    }
    r.compare = render::compare_framebuffers(reference, rendered, thresholds);
    // The mask does not model tubes: scenes with them are judged exactly, with no pixel masked.
    if (!scene.scene.tubes.empty() && level == AgreementLevel::impostor) {
        throw ValueError(
            fmt::format("scene '{}' has tubes: judge it at the exact level", scene.name));
    }
    const auto mask =
        scene.scene.tubes.empty()
            ? dilate(ambiguous_pixels(scene.scene, scene.camera, scene.width, scene.height),
                     scene.width, scene.height, kAmbiguityDilation)
            : std::vector<std::uint8_t>(reference.object.size(), 0);
    r.ambiguous = static_cast<std::size_t>(std::count(mask.begin(), mask.end(), 1));
    r.masked = masked_id_agreement(reference, rendered, mask);
    if (level == AgreementLevel::exact) {
        r.failures = r.compare.failures;
        return r;
    }
    if (r.masked.covered_outside == 0) {
        r.failures.emplace_back("no covered pixel outside the ambiguity mask to compare");
        return r;
    }
    const double agree = 1.0 - static_cast<double>(r.masked.mismatched_outside) /
                                   static_cast<double>(r.masked.covered_outside);
    if (agree < kMinIdAgreementOutsideMask) {
        r.failures.push_back(fmt::format(
            "outside the ambiguity mask (dilated by {} px) {:.3f}% of covered pixels show the "
            "same item < {:.3f}%",
            kAmbiguityDilation, 100.0 * agree, 100.0 * kMinIdAgreementOutsideMask));
    }
    return r;
}

Framebuffer render_agreement_scene(render::Renderer& renderer, const AgreementScene& scene,
                                   const std::string& mode) {
    render::RenderSettings settings;
    settings.width = scene.width;
    settings.height = scene.height;
    settings.quality = render::Quality::interactive;
    settings.mode = mode;
    Framebuffer fb;
    renderer.render(scene.camera, settings, fb);
    return fb;
}

}  // namespace granary::testing
