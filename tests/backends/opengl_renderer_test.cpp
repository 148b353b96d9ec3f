// The OpenGL backend against truth computed here: buffer sizes from the documented particle
// layout, coverage, depth and IDs of spheres under an orthographic camera worked out in double
// precision, colours from shading.h, and chunked uploads against one buffer. Skipped (with the
// reason) where no headless OpenGL 4.5 context can be made.
#include "backends/opengl/opengl_renderer.h"

#include "backends/opengl/no_context_error.h"

#include "backends/registry.h"
#include "backends/shading.h"
#include "core/error.h"
#include "scene/camera.h"
#include "scene/framebuffer_compare.h"
#include "tests/support/skip_policy.h"

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace granary::render {
namespace {

constexpr std::array<const char*, 3> kModes = {"sprite", "flat", "exact"};
constexpr float kInf = std::numeric_limits<float>::infinity();
// An ID that needs all 64 bits of the ID buffer's two words.
constexpr std::uint64_t kBigId = (std::uint64_t{1} << 41) + 12345;

// Whether a renderer can be made here, tried once: only the want of an OpenGL 4.5 context
// (NoOpenGLContextError) is the machine's doing; any other error is the backend's fault.
struct Probe {
    std::optional<std::string> no_context;  ///< why no context can be made here
    std::optional<std::string> broken;      ///< why the backend failed where one can
};

const Probe& probe() {
    static const Probe result = [] {
        Probe p;
        try {
            const OpenGLRenderer renderer;
        } catch (const NoOpenGLContextError& e) {
            p.no_context = e.what();
        } catch (const Error& e) {
            p.broken = e.what();
        }
        return p;
    }();
    return result;
}

class OpenGLRendererTest : public ::testing::Test {
  protected:
    void SetUp() override {
        if (const auto& why = probe().broken) {
            FAIL() << "the OpenGL backend cannot be constructed: " << *why;
        }
        if (const auto& why = probe().no_context) {
            GRANARY_SKIP_UNLESS_REQUIRED("no OpenGL context: " + *why);
        }
    }
};

// ---- An orthographic camera looking down -z, and its pixel grid in double precision ----

// `pixel` world units per pixel, the view centred on the origin, the eye at z = 2.
Camera ortho_down(int height_px, double pixel) {
    Camera c;
    c.projection = Projection::orthographic;
    c.eye = {0.0f, 0.0f, 2.0f};
    c.look_at = {0.0f, 0.0f, 0.0f};
    c.up = {0.0f, 1.0f, 0.0f};
    c.ortho_height = static_cast<float>(height_px * pixel);
    c.auto_fit = false;
    return c;
}

// Pixel centres in world x, y (README "Camera": right = +x, up = +y for this camera).
struct Grid {
    int w = 0, h = 0;
    double cx = 0.0, cy = 0.0, half_height = 0.0, half_width = 0.0;

    Grid(const Camera& c, int width, int height)
        : w(width),
          h(height),
          cx(c.eye.x),
          cy(c.eye.y),
          half_height(double{c.ortho_height} / 2),
          half_width(double{c.ortho_height} / 2 * width / height) {}
    [[nodiscard]] glm::dvec2 centre(int x, int y) const {
        return {cx + (2.0 * (x + 0.5) / w - 1.0) * half_width,
                cy + (1.0 - 2.0 * (y + 0.5) / h) * half_height};
    }
    [[nodiscard]] double pixel_size() const { return 2.0 * half_height / h; }
    [[nodiscard]] std::size_t index(int x, int y) const {
        return static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
               static_cast<std::size_t>(x);
    }
};

struct Sphere {
    glm::dvec3 c;
    double r;
};

// A sphere as the scene holds it (float), in double precision.
Sphere make_sphere(float x, float y, float z, float r) {
    return {glm::dvec3(x, y, z), double{r}};
}

enum class Inside { no, yes, unsure };

// Whether the pixel-centre ray meets the sphere, with a margin of a thousandth of a pixel in
// which float arithmetic may decide either way.
Inside inside(const Grid& g, int x, int y, const Sphere& s) {
    const glm::dvec2 p = g.centre(x, y);
    const double rho = glm::length(p - glm::dvec2(s.c));
    const double margin = 1e-3 * g.pixel_size();
    return rho < s.r - margin ? Inside::yes : rho > s.r + margin ? Inside::no : Inside::unsure;
}

// Pixel centres inside the projected circle, counted directly.
std::size_t analytic_coverage(const Grid& g, const Sphere& s, std::size_t* unsure = nullptr) {
    std::size_t n = 0;
    for (int y = 0; y < g.h; ++y) {
        for (int x = 0; x < g.w; ++x) {
            const Inside in = inside(g, x, y, s);
            n += in == Inside::yes ? 1 : 0;
            if (unsure != nullptr && in == Inside::unsure) {
                ++*unsure;
            }
        }
    }
    return n;
}

// ---- Scenes ----

ParticleBatch one_sphere(const std::string& name, const Sphere& s, std::uint64_t id,
                         glm::vec3 color) {
    ParticleBatch b;
    b.name = name;
    b.spheres = {glm::vec4(glm::vec3(s.c), static_cast<float>(s.r))};
    b.ids = {id};
    b.coloring.color = color;
    return b;
}

RenderSettings settings(int w, int h, const std::string& mode) {
    RenderSettings s;
    s.width = w;
    s.height = h;
    s.mode = mode;
    return s;
}

Framebuffer render(OpenGLRenderer& r, const Camera& camera, const RenderSettings& s) {
    Framebuffer fb;
    r.render(camera, s, fb);
    return fb;
}

// A camera at z = 2 looking down -z at the origin, y up.
Camera looking_down(Projection projection, float ortho_height, float fov_y_degrees) {
    Camera camera;
    camera.projection = projection;
    camera.eye = glm::vec3(0.0f, 0.0f, 2.0f);
    camera.look_at = glm::vec3(0.0f);
    camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
    camera.ortho_height = ortho_height;
    camera.fov_y_degrees = fov_y_degrees;
    camera.auto_fit = false;
    return camera;
}

// The reference: `scene` through the embree backend at interactive quality.
Framebuffer embree_render(const Scene& scene, const Camera& camera, int w, int h) {
    auto embree = create_renderer("embree");
    embree->set_scene(scene);
    Framebuffer reference;
    embree->render(camera, settings(w, h, ""), reference);
    return reference;
}

glm::vec3 rgb_at(const Framebuffer& fb, std::size_t i) {
    return {fb.rgba[4 * i], fb.rgba[4 * i + 1], fb.rgba[4 * i + 2]};
}

// The colour shading.h gives sphere `s` (base colour `base`) at pixel (x, y) of an
// orthographic view down -z: N from the exact hit, V = -forward.
glm::vec3 expected_shade(const Scene& scene, const Camera& camera, const Grid& g, int x, int y,
                         const Sphere& s, glm::vec3 base) {
    const CameraFrame f = camera_frame(camera, g.w, g.h);
    const glm::dvec2 d = (g.centre(x, y) - glm::dvec2(s.c)) / s.r;
    const double nz = std::sqrt(std::max(0.0, 1.0 - glm::dot(d, d)));
    const glm::vec3 n = glm::normalize(glm::vec3(glm::dvec3(d, nz)));
    const glm::vec3 view = -f.forward;
    return shading::shade(base, shading::facing(n, view), view,
                          shading::light_directions(scene.lights, f), scene.lights);
}

// An opaque sphere and what it should put in the framebuffer.
struct Expected {
    Sphere sphere;
    std::uint32_t object;
    std::uint64_t id;
    glm::vec3 color;
};

// Every pixel of `fb` against opaque spheres that do not overlap on screen, drawn in `mode`
// under an orthographic camera from above: object, ID, alpha 1 and depth (exact: the ray's
// entry; flat and sprite: the centre's) where a sphere is, unsure pixels at the rim excepted;
// background where none is; colour from shading.h inside 0.9 of the radius (the sprite's from
// its texture, to 1e-2). Returns the pixels each sphere's object covers.
std::vector<std::size_t> check_opaque_spheres(const Framebuffer& fb, const Scene& scene,
                                              const Camera& camera,
                                              const std::vector<Expected>& spheres,
                                              const std::string& mode) {
    const Grid g(camera, fb.width, fb.height);
    std::vector<std::size_t> covered(spheres.size(), 0);
    std::size_t wrong_object = 0, wrong_id = 0, wrong_depth = 0, wrong_color = 0, wrong_bg = 0;
    std::ostringstream first;
    const double eye_z = camera.eye.z;
    for (int y = 0; y < g.h; ++y) {
        for (int x = 0; x < g.w; ++x) {
            const std::size_t i = g.index(x, y);
            std::optional<std::size_t> owner;
            bool unsure = false;
            for (std::size_t k = 0; k < spheres.size(); ++k) {
                const Inside in = inside(g, x, y, spheres[k].sphere);
                if (in == Inside::yes) {
                    owner = k;
                } else if (in == Inside::unsure) {
                    unsure = true;
                }
            }
            for (std::size_t k = 0; k < spheres.size(); ++k) {
                covered[k] += fb.object[i] == spheres[k].object ? 1 : 0;
            }
            if (unsure) {
                continue;
            }
            if (!owner) {
                const bool bg = fb.object[i] == kNoObject && fb.id[i] == 0 && fb.depth[i] == kInf &&
                                rgb_at(fb, i) == scene.background && fb.rgba[4 * i + 3] == 0.0f;
                if (!bg && wrong_bg++ == 0) {
                    first << "background expected at (" << x << ", " << y << "), object "
                          << fb.object[i] << "; ";
                }
                continue;
            }
            const Expected& e = spheres[*owner];
            if (fb.object[i] != e.object) {
                if (wrong_object++ == 0) {
                    first << "object " << fb.object[i] << " at (" << x << ", " << y
                          << "), expected " << e.object << "; ";
                }
                continue;
            }
            if (fb.id[i] != e.id && wrong_id++ == 0) {
                first << "id " << fb.id[i] << " at (" << x << ", " << y << "), expected " << e.id
                      << "; ";
            }
            const glm::dvec2 d = g.centre(x, y) - glm::dvec2(e.sphere.c);
            const double rho2 = glm::dot(d, d);
            const double centre_depth = eye_z - e.sphere.c.z;
            const double want = mode == "exact"
                                    ? centre_depth - std::sqrt(e.sphere.r * e.sphere.r - rho2)
                                    : centre_depth;
            // Near the rim the exact depth is ill-conditioned in float: looser there.
            const bool interior = rho2 < 0.81 * e.sphere.r * e.sphere.r;
            const double tol =
                (interior || mode != "exact") ? 1e-5 * centre_depth : 1e-3 * e.sphere.r + 1e-5;
            if (!(std::abs(double{fb.depth[i]} - want) <= tol) && wrong_depth++ == 0) {
                first << "depth " << fb.depth[i] << " at (" << x << ", " << y << "), expected "
                      << want << "; ";
            }
            if (fb.rgba[4 * i + 3] != 1.0f && wrong_color++ == 0) {
                first << "alpha " << fb.rgba[4 * i + 3] << " at (" << x << ", " << y << "); ";
            }
            if (interior) {
                const glm::vec3 c = expected_shade(scene, camera, g, x, y, e.sphere, e.color);
                // The sprite's shading comes from a 64 × 64 texture, bilinearly filtered.
                const float tol_c = mode == "sprite" ? 1e-2f : 2e-4f;
                const glm::vec3 got = rgb_at(fb, i);
                const float err = glm::length(got - c);
                if (!(err <= tol_c) && wrong_color++ == 0) {
                    first << "colour (" << got.x << ", " << got.y << ", " << got.z << ") at (" << x
                          << ", " << y << "), expected (" << c.x << ", " << c.y << ", " << c.z
                          << "); ";
                }
            }
        }
    }
    EXPECT_EQ(wrong_object, 0u) << mode << ": " << first.str();
    EXPECT_EQ(wrong_id, 0u) << mode << ": " << first.str();
    EXPECT_EQ(wrong_depth, 0u) << mode << ": " << first.str();
    EXPECT_EQ(wrong_color, 0u) << mode << ": " << first.str();
    EXPECT_EQ(wrong_bg, 0u) << mode << ": " << first.str();
    return covered;
}

// ---- Framebuffers compared bit for bit ----

// What differs between two framebuffers (empty when nothing does): object, id and depth bit
// for bit, rgba by more than 1e-6.
std::string differences(const Framebuffer& a, const Framebuffer& b) {
    std::ostringstream out;
    if (a.width != b.width || a.height != b.height) {
        out << "sizes differ";
        return out.str();
    }
    std::size_t object = 0, id = 0, depth = 0, rgba = 0;
    for (std::size_t i = 0; i < a.pixel_count(); ++i) {
        object += a.object[i] != b.object[i] ? 1 : 0;
        id += a.id[i] != b.id[i] ? 1 : 0;
        depth +=
            std::bit_cast<std::uint32_t>(a.depth[i]) != std::bit_cast<std::uint32_t>(b.depth[i])
                ? 1
                : 0;
        bool off = false;
        for (std::size_t k = 0; k < 4; ++k) {
            off = off || !(std::abs(a.rgba[4 * i + k] - b.rgba[4 * i + k]) <= 1e-6f);
        }
        if (off && rgba == 0) {
            out << "first rgba difference at pixel " << i << "; ";
        }
        rgba += off ? 1 : 0;
    }
    if (object + id + depth + rgba == 0) {
        return "";
    }
    out << object << " object, " << id << " id, " << depth << " depth, " << rgba
        << " rgba pixels differ";
    return out.str();
}

// ---- Memory ----

TEST_F(OpenGLRendererTest, ParticleBuffersHoldSixteenBytesAParticlePlusWhatTheBatchNeeds) {
    constexpr std::size_t n = 2500;
    // Chunks of 1000: three chunks, the last one partial, must add up to the same bytes.
    for (const std::size_t chunk : {std::size_t{1000}, std::size_t{1} << 22}) {
        OpenGLRenderer r(chunk);
        ParticleBatch base;
        base.name = "p";
        for (std::size_t i = 0; i < n; ++i) {
            const float t = static_cast<float>(i) / n;
            base.spheres.emplace_back(t, 1.0f - t, 0.5f * t, 0.001f + 0.01f * t);
        }
        std::vector<float> scalar(n);
        std::vector<glm::vec3> colors(n);
        for (std::size_t i = 0; i < n; ++i) {
            scalar[i] = static_cast<float>(i % 17);
            colors[i] = glm::vec3(static_cast<float>(i % 5) / 5.0f, 0.5f, 0.25f);
        }
        struct Case {
            const char* what;
            bool scalar, colors, opacity;
            std::size_t bytes;
        };
        const Case cases[] = {
            {"one colour", false, false, false, 16},
            {"a scalar", true, false, false, 16},
            {"per-item colours", false, true, false, 28},
            {"a scalar and per-particle opacity", true, false, true, 20},
            {"one colour and per-particle opacity", false, false, true, 20},
            {"per-item colours and per-particle opacity", false, true, true, 32},
        };
        for (const Case& c : cases) {
            SCOPED_TRACE(::testing::Message() << c.what << ", chunks of " << chunk);
            Scene scene;
            ParticleBatch b = base;
            if (c.scalar) {
                b.coloring.scalar = scalar;
                b.coloring.mapping = {"viridis", 0.0f, 16.0f};
            }
            if (c.colors) {
                b.coloring.colors = colors;
            }
            if (c.opacity) {
                b.opacity.scalar = scalar;
                b.opacity.mapping = {0.0f, 16.0f, 0.2f, 1.0f};
            } else {
                b.opacity.opacity = 0.5f;  // one opacity, translucent: still nothing per item
            }
            scene.particles.push_back(std::move(b));
            r.set_scene(scene);
            const OpenGLStats s = r.stats();
            EXPECT_EQ(s.particles, n);
            EXPECT_EQ(s.particle_gpu_bytes, c.bytes * n);
            EXPECT_GE(s.gpu_bytes, s.particle_gpu_bytes);
            EXPECT_FALSE(s.context.empty());
        }
        // Two batches add up; a mesh counts in gpu_bytes but not in the particle buffers.
        Scene two;
        two.particles.push_back(base);
        two.particles.push_back(base);
        two.particles[1].coloring.colors = colors;
        two.particles[1].spheres.resize(1000);
        two.particles[1].coloring.colors.resize(1000);
        TriangleMesh mesh;
        mesh.name = "plane";
        mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
        mesh.triangles = {{0, 1, 2}};
        two.meshes.push_back(mesh);
        r.set_scene(two);
        const OpenGLStats s = r.stats();
        EXPECT_EQ(s.particles, n + 1000);
        EXPECT_EQ(s.particle_gpu_bytes, 16 * n + 28 * 1000);
        EXPECT_GT(s.gpu_bytes, s.particle_gpu_bytes);
        EXPECT_GT(s.upload_seconds, 0.0);
    }
}

// ---- Chunks ----

// 20,000 random spheres, coloured by a scalar, about 15 % translucent and 5 % invisible by an
// opacity scalar (ramp 0 → 1 over 0 → 1: -1 is opacity 0, 0.3 … 0.8 translucent, 2 opaque),
// with 64-bit IDs; an opaque plane and a translucent one cut through them.
Scene random_scene() {
    Scene scene;
    std::mt19937 rng(20240601);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    ParticleBatch b;
    b.name = "random";
    constexpr std::size_t n = 20000;
    for (std::size_t i = 0; i < n; ++i) {
        b.spheres.emplace_back(unit(rng), unit(rng), unit(rng), 0.004f + 0.01f * unit(rng));
        b.ids.push_back((std::uint64_t{1} << 40) + 7 * i);
        b.coloring.scalar.push_back(unit(rng));
        const float u = unit(rng);
        b.opacity.scalar.push_back(u < 0.05f  ? -1.0f
                                   : u < 0.2f ? 0.3f + 0.5f * (u - 0.05f) / 0.15f
                                              : 2.0f);
    }
    b.coloring.mapping = {"viridis", 0.0f, 1.0f};
    b.opacity.mapping = {0.0f, 1.0f, 0.0f, 1.0f};
    scene.particles.push_back(std::move(b));
    TriangleMesh plane;
    plane.name = "plane";
    plane.vertices = {
        {-0.2f, -0.2f, 0.3f}, {1.2f, -0.2f, 0.5f}, {1.2f, 1.2f, 0.7f}, {-0.2f, 1.2f, 0.5f}};
    plane.triangles = {{0, 1, 2}, {0, 2, 3}};
    plane.coloring.color = {0.7f, 0.7f, 0.75f};
    scene.meshes.push_back(plane);
    TriangleMesh glass;
    glass.name = "glass";
    for (int k = 0; k <= 4; ++k) {
        const float z = 0.25f * static_cast<float>(k);
        glass.vertices.emplace_back(0.5f, -0.1f, z);
        glass.vertices.emplace_back(0.55f, 1.1f, z);
    }
    for (std::uint32_t k = 0; k < 4; ++k) {
        glass.triangles.push_back({2 * k, 2 * k + 1, 2 * k + 3});
        glass.triangles.push_back({2 * k, 2 * k + 3, 2 * k + 2});
    }
    glass.coloring.color = {0.2f, 0.4f, 0.9f};
    glass.opacity = 0.4f;
    scene.meshes.push_back(glass);
    return scene;
}

TEST_F(OpenGLRendererTest, TwentyChunksDrawWhatOneChunkDraws) {
    const Scene scene = random_scene();
    const auto& b = scene.particles[0];
    std::size_t invisible = 0, translucent = 0;
    for (std::size_t i = 0; i < b.size(); ++i) {
        const float a = shading::item_opacity(b.opacity, i);
        invisible += a == 0.0f ? 1 : 0;
        translucent += a > 0.0f && a < 1.0f ? 1 : 0;
    }
    ASSERT_GT(invisible, 500u);
    ASSERT_GT(translucent, 2000u);

    constexpr int w = 160, h = 120;
    Camera camera;
    camera.eye = {2.2f, -1.6f, 1.9f};
    camera.look_at = {0.5f, 0.5f, 0.5f};
    camera.up = {0, 0, 1};
    camera.fov_y_degrees = 30.0f;
    camera = fit_camera(camera, scene.bounds(), w, h);
    OpenGLRenderer chunked(1000);
    OpenGLRenderer whole;
    chunked.set_scene(scene);
    whole.set_scene(scene);
    for (const char* mode : kModes) {
        SCOPED_TRACE(mode);
        const Framebuffer a = render(whole, camera, settings(w, h, mode));
        const Framebuffer c = render(chunked, camera, settings(w, h, mode));
        EXPECT_EQ(differences(a, c), "");
        // Not a trivial picture: many particles, both meshes, translucent pixels.
        std::size_t particles = 0, plane = 0, see_through = 0;
        std::vector<std::uint64_t> ids;
        for (std::size_t i = 0; i < a.pixel_count(); ++i) {
            if (a.object[i] == scene.object_of_particles(0)) {
                ++particles;
                ids.push_back(a.id[i]);
                EXPECT_GE(a.id[i], std::uint64_t{1} << 40);
                EXPECT_EQ((a.id[i] - (std::uint64_t{1} << 40)) % 7, 0u);
            }
            plane += a.object[i] == scene.object_of_mesh(0) ? 1 : 0;
            see_through += a.rgba[4 * i + 3] > 0.0f && a.rgba[4 * i + 3] < 0.999f ? 1 : 0;
        }
        std::sort(ids.begin(), ids.end());
        ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
        EXPECT_GT(particles, a.pixel_count() / 10);
        EXPECT_GT(ids.size(), 1000u);
        EXPECT_GT(plane, 100u);
        EXPECT_GT(see_through, 20u);
        // The particles of opacity 0 never own a pixel.
        for (const std::uint64_t id : ids) {
            const std::size_t k = (id - (std::uint64_t{1} << 40)) / 7;
            ASSERT_LT(k, b.size());
            EXPECT_TRUE(shading::is_opaque(shading::item_opacity(b.opacity, k)))
                << "particle " << k;
        }
    }
    EXPECT_EQ(chunked.stats().particle_gpu_bytes, whole.stats().particle_gpu_bytes);
}

TEST_F(OpenGLRendererTest, ThreeParticlesInChunksOfTwo) {
    constexpr int w = 65, h = 49;
    const Camera camera = ortho_down(h, 0.01);
    Scene scene;
    ParticleBatch b;
    b.name = "three";
    // Particle 1 (translucent) in the first chunk with 0; particle 2 alone in the second. The
    // radii are 1, 3/4 and 7/8 of the largest: exact in the half-float radius word.
    constexpr float r0 = 0.0803f;
    const Sphere s0 = make_sphere(-0.2f, 0.0f, 0.0f, r0);
    const Sphere s2 = make_sphere(0.2f, 0.05f, -0.1f, 0.875f * r0);
    b.spheres = {
        {-0.2f, 0.0f, 0.0f, r0}, {0.0f, 0.0f, 0.1f, 0.75f * r0}, {0.2f, 0.05f, -0.1f, 0.875f * r0}};
    b.ids = {kBigId, kBigId + 1, kBigId + 2};
    b.coloring.colors = {{0.9f, 0.2f, 0.1f}, {0.1f, 0.9f, 0.2f}, {0.1f, 0.2f, 0.9f}};
    b.opacity.scalar = {1.0f, 0.5f, 1.0f};
    b.opacity.mapping = {0.0f, 1.0f, 0.0f, 1.0f};
    scene.particles.push_back(b);
    OpenGLRenderer twos(2);
    OpenGLRenderer whole;
    twos.set_scene(scene);
    whole.set_scene(scene);
    EXPECT_EQ(twos.stats().particle_gpu_bytes, 32u * 3u);
    const Grid g(camera, w, h);
    std::size_t unsure = 0;
    const std::size_t opaque_pixels =
        analytic_coverage(g, s0, &unsure) + analytic_coverage(g, s2, &unsure);
    ASSERT_EQ(unsure, 0u);
    for (const char* mode : kModes) {
        SCOPED_TRACE(mode);
        const Framebuffer a = render(whole, camera, settings(w, h, mode));
        const Framebuffer c = render(twos, camera, settings(w, h, mode));
        EXPECT_EQ(differences(a, c), "");
        // Pixel centres on the particles' centres: x = -0.2, 0, 0.2 are columns 12, 32, 52;
        // y = 0 is row 24, y = 0.05 row 19.
        EXPECT_EQ(c.object[g.index(12, 24)], 1u);
        EXPECT_EQ(c.id[g.index(12, 24)], kBigId);
        EXPECT_EQ(c.object[g.index(52, 19)], 1u);
        EXPECT_EQ(c.id[g.index(52, 19)], kBigId + 2);
        EXPECT_EQ(c.object[g.index(32, 24)], kNoObject);
        EXPECT_NEAR(c.rgba[4 * g.index(32, 24) + 3], 0.5f, 1e-6f);
        EXPECT_EQ(std::count(c.object.begin(), c.object.end(), 1u),
                  static_cast<std::ptrdiff_t>(opaque_pixels));
    }
    // Without IDs a particle is named by its index in the batch, not in its chunk.
    Scene unnamed = scene;
    unnamed.particles[0].ids.clear();
    twos.set_scene(unnamed);
    const Framebuffer fb = render(twos, camera, settings(w, h, "exact"));
    EXPECT_EQ(fb.id[g.index(12, 24)], 0u);
    EXPECT_EQ(fb.object[g.index(52, 19)], 1u);
    EXPECT_EQ(fb.id[g.index(52, 19)], 2u);
}

// ---- One sphere, analytically ----

TEST_F(OpenGLRendererTest, OneSphereFromAboveInEachMode) {
    // 65 × 49 so that the centre pixel's centre is the sphere's centre.
    constexpr int w = 65, h = 49;
    const Camera camera = ortho_down(h, 0.01);  // eye at z = 2
    const Sphere s = make_sphere(0.0f, 0.0f, 0.0f, 0.1037f);
    const glm::vec3 color{0.3f, 0.5f, 0.8f};
    Scene scene;
    scene.particles.push_back(one_sphere("one", s, kBigId, color));
    OpenGLRenderer r;
    r.set_scene(scene);
    const Grid g(camera, w, h);
    std::size_t unsure = 0;
    const std::size_t want = analytic_coverage(g, s, &unsure);
    ASSERT_EQ(unsure, 0u) << "choose a radius away from pixel centres";
    ASSERT_GT(want, 300u);
    const std::size_t centre = g.index(32, 24);
    for (const char* mode : kModes) {
        SCOPED_TRACE(mode);
        const Framebuffer fb = render(r, camera, settings(w, h, mode));
        ASSERT_EQ(fb.width, w);
        ASSERT_EQ(fb.height, h);
        const auto covered =
            check_opaque_spheres(fb, scene, camera, {{s, 1u, kBigId, color}}, mode);
        EXPECT_EQ(covered[0], want);
        const float eye_distance = 2.0f;
        const float expected_depth =
            std::string(mode) == "exact" ? eye_distance - static_cast<float>(s.r) : eye_distance;
        EXPECT_NEAR(fb.depth[centre], expected_depth, 1e-5f * expected_depth);
        EXPECT_EQ(fb.object[centre], 1u);
        EXPECT_EQ(fb.id[centre], kBigId);
        EXPECT_NEAR(fb.scene_diagonal, 2.0f * std::sqrt(3.0f) * static_cast<float>(s.r), 1e-6f);
    }
    // A mode left empty is exact.
    const Framebuffer def = render(r, camera, settings(w, h, ""));
    const Framebuffer exact = render(r, camera, settings(w, h, "exact"));
    EXPECT_EQ(differences(def, exact), "");
}

TEST_F(OpenGLRendererTest, SpheresOfEverySizeAndDepthAreFiledWhereTheyReach) {
    // The compute rasteriser files a sphere under every 8 × 8 tile its bounds reach and under
    // the depth bucket of its nearest point: from 1.3 to 40 pixels in radius (one tile to a
    // 10 × 10 block, the 2 × 2 fast path and the other), placed off the tile grid, at depths
    // from the front to the back of the scene. Every pixel must be the analytic one.
    constexpr int w = 320, h = 256;
    constexpr double pixel = 0.01;
    const Camera camera = ortho_down(h, pixel);  // eye at z = 2
    const Grid g(camera, w, h);
    // Fractions of the largest with few bits, so that the half-float radius word holds them
    // exactly and the analytic rims are the drawn ones.
    const std::array<double, 9> radii_px = {1.25, 2.5, 3.75, 5.625, 7.5, 11.25, 17.5, 26.25, 40.0};
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> jitter(0.0, 8.0);
    std::vector<Expected> spheres;
    ParticleBatch b;
    b.name = "sizes";
    double x = -g.half_width + 2 * pixel;
    double row_y = g.half_height - 2 * pixel;
    double row_height = 0.0;
    for (int k = 0; k < 27; ++k) {
        const double r = radii_px[static_cast<std::size_t>(k) % radii_px.size()] * pixel;
        const double dx = jitter(rng) * pixel;
        if (x + dx + 2 * r > g.half_width - 2 * pixel) {
            x = -g.half_width + 2 * pixel;
            row_y -= row_height + 2 * pixel;
            row_height = 0.0;
        }
        const double z = -1.5 + 2.4 * (k % 5) / 4.0;
        const Sphere s = make_sphere(static_cast<float>(x + dx + r),
                                     static_cast<float>(row_y - r - jitter(rng) * pixel),
                                     static_cast<float>(z), static_cast<float>(r));
        if (s.c.y - s.r < -g.half_height + pixel) {
            break;
        }
        x += dx + 2 * r + 2 * pixel;
        row_height = std::max(row_height, 2 * r + 8 * pixel);
        b.spheres.emplace_back(glm::vec3(s.c), static_cast<float>(s.r));
        b.ids.push_back(kBigId + static_cast<std::uint64_t>(k));
        spheres.push_back(
            {s, 1u, kBigId + static_cast<std::uint64_t>(k), glm::vec3(0.6f, 0.4f, 0.2f)});
    }
    ASSERT_GE(spheres.size(), 18u) << "the layout must hold two of every size";
    b.coloring.color = glm::vec3(0.6f, 0.4f, 0.2f);
    Scene scene;
    scene.particles.push_back(b);
    OpenGLRenderer r;
    r.set_scene(scene);
    for (const char* mode : {"flat", "exact"}) {
        SCOPED_TRACE(mode);
        const Framebuffer fb = render(r, camera, settings(w, h, mode));
        check_opaque_spheres(fb, scene, camera, spheres, mode);
        for (std::size_t k = 0; k < spheres.size(); ++k) {
            std::size_t unsure = 0;
            const std::size_t want = analytic_coverage(g, spheres[k].sphere, &unsure);
            const auto covered =
                static_cast<std::size_t>(std::count(fb.id.begin(), fb.id.end(), spheres[k].id));
            EXPECT_GE(covered, want) << "sphere " << k;
            EXPECT_LE(covered, want + unsure) << "sphere " << k;
        }
    }
}

TEST_F(OpenGLRendererTest, AStaircaseAcrossTheDepthBucketsShowsItsNearestAsEmbreeDoes) {
    // Sixteen equal spheres in a staircase seen from above, each a step to the side of and
    // farther than the last, so each shows a crescent beside the one in front: their nearest
    // points lie two depth buckets apart, every pixel stops in another, and the crescents must
    // be Embree's. About 20 pixels in radius: the compute rasteriser draws them all.
    Scene scene;
    ParticleBatch b;
    b.name = "staircase";
    for (int k = 0; k < 16; ++k) {
        b.spheres.emplace_back(-0.25f + 0.0333f * static_cast<float>(k), 0.0f,
                               -0.1f * static_cast<float>(k), 0.111f);
        b.ids.push_back(kBigId + static_cast<std::uint64_t>(k));
        b.coloring.scalar.push_back(static_cast<float>(k) / 15.0f);
    }
    scene.particles.push_back(b);
    for (const Projection projection : {Projection::orthographic, Projection::perspective}) {
        SCOPED_TRACE(projection == Projection::orthographic ? "orthographic" : "perspective");
        const Camera camera = looking_down(projection, 1.0f, 30.0f);
        const Framebuffer reference = embree_render(scene, camera, 240, 180);
        OpenGLRenderer gl;
        gl.set_scene(scene);
        const Framebuffer got = render(gl, camera, settings(240, 180, "exact"));
        std::set<std::uint64_t> seen;
        for (std::size_t i = 0; i < got.pixel_count(); ++i) {
            seen.insert(got.id[i]);
        }
        EXPECT_EQ(seen.size(), 17u) << "every sphere and the background are seen";
        const auto c = compare_framebuffers(reference, got, CompareThresholds{});
        EXPECT_LE(c.id_mismatch_share, 0.002) << c.id_mismatch_pixels << " pixels differ";
        EXPECT_LE(c.depth_error_p99, 1e-5);
    }
}

TEST_F(OpenGLRendererTest, BothLaneLayoutsOfTheComputeShadingDrawTheSameFrame) {
    // The compute shading gives a SIMD lane a tile on CPU rasterisers and a column of pixels on
    // GPUs (GRANARY_OPENGL_LANES forces either): the same tests in the same order, so the same
    // frame bit for bit. A dense random bed in perspective, in two chunks.
    Scene scene;
    ParticleBatch b;
    b.name = "bed";
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (int k = 0; k < 6000; ++k) {
        b.spheres.emplace_back(u(rng), u(rng), 0.5f * u(rng), 0.01f + 0.03f * u(rng));
        b.ids.push_back(kBigId + static_cast<std::uint64_t>(k));
        b.coloring.scalar.push_back(u(rng));
    }
    scene.particles.push_back(b);
    Camera camera;
    camera.eye = glm::vec3(1.6f, -1.2f, 1.4f);
    camera.look_at = glm::vec3(0.5f, 0.5f, 0.2f);
    camera.up = glm::vec3(0.0f, 0.0f, 1.0f);
    camera.auto_fit = false;
    std::array<Framebuffer, 2> frames;
    for (const char* mode : {"exact", "flat"}) {
        SCOPED_TRACE(mode);
        for (std::size_t v = 0; v < 2; ++v) {
            ::setenv("GRANARY_OPENGL_LANES", v == 0 ? "tiles" : "pixels", 1);
            OpenGLRenderer r(4000);
            r.set_scene(scene);
            frames[v] = render(r, camera, settings(203, 151, mode));
        }
        ::unsetenv("GRANARY_OPENGL_LANES");
        std::set<std::uint64_t> seen(frames[0].id.begin(), frames[0].id.end());
        EXPECT_GT(seen.size(), 500u) << "a bed, not a few spheres";
        EXPECT_EQ(differences(frames[0], frames[1]), "");
    }
}

TEST_F(OpenGLRendererTest, LargeAndOffScreenSpheresTakeTheQuadPath) {
    constexpr int w = 800, h = 600;
    const Camera camera = ortho_down(h, 0.001);  // a pixel is 0.001; the view 0.8 × 0.6
    // 600.8 pixels across (larger than any point llvmpipe draws); centred off screen to the
    // left, 90 pixels in radius, 60 of them on screen; a small one off the top-right corner.
    const Sphere big = make_sphere(0.0f, 0.0f, 0.0f, 0.3004f);
    const Sphere left = make_sphere(-0.43031f, 0.05013f, 0.05f, 0.09017f);
    const Sphere corner = make_sphere(0.4033f, 0.3021f, -0.05f, 0.0127f);
    // Centred below the bottom edge.
    const Sphere below = make_sphere(-0.33f, -0.3067f, 0.02f, 0.0211f);
    Scene scene;
    scene.particles.push_back(one_sphere("big", big, kBigId, {0.8f, 0.3f, 0.3f}));
    scene.particles.push_back(one_sphere("left", left, kBigId + 10, {0.3f, 0.8f, 0.3f}));
    scene.particles.push_back(one_sphere("corner", corner, 5, {0.3f, 0.3f, 0.8f}));
    scene.particles.push_back(one_sphere("below", below, 6, {0.5f, 0.5f, 0.5f}));
    const std::vector<Expected> spheres = {{big, 1u, kBigId, {0.8f, 0.3f, 0.3f}},
                                           {left, 2u, kBigId + 10, {0.3f, 0.8f, 0.3f}},
                                           {corner, 3u, 5, {0.3f, 0.3f, 0.8f}},
                                           {below, 4u, 6, {0.5f, 0.5f, 0.5f}}};
    const Grid g(camera, w, h);
    // Pixel centres certainly inside, and those within a thousandth of a pixel of the rim
    // (float rounding may take them either way).
    std::vector<std::size_t> want, unsure(spheres.size(), 0);
    for (std::size_t k = 0; k < spheres.size(); ++k) {
        want.push_back(analytic_coverage(g, spheres[k].sphere, &unsure[k]));
    }
    ASSERT_GT(want[0], 200000u);
    ASSERT_GT(want[1], 5000u);
    ASSERT_GT(want[2], 10u);
    ASSERT_GT(want[3], 100u);
    OpenGLRenderer r;
    r.set_scene(scene);
    for (const char* mode : kModes) {
        SCOPED_TRACE(mode);
        const Framebuffer fb = render(r, camera, settings(w, h, mode));
        const auto covered = check_opaque_spheres(fb, scene, camera, spheres, mode);
        for (std::size_t k = 0; k < spheres.size(); ++k) {
            EXPECT_GE(covered[k], want[k]) << "sphere " << k;
            EXPECT_LE(covered[k], want[k] + unsure[k]) << "sphere " << k;
        }
    }
}

// ---- Opacity ----

TEST_F(OpenGLRendererTest, TranslucentAndInvisibleSpheres) {
    constexpr int w = 65, h = 49;
    const Camera camera = ortho_down(h, 0.01);
    const Grid g(camera, w, h);
    const glm::vec3 glass_color{0.9f, 0.3f, 0.2f};
    const glm::vec3 solid_color{0.2f, 0.6f, 0.3f};
    constexpr float a = 0.4f;
    // A over nothing; B over the opaque C; D (opacity 0 by its scalar) next to the opaque E of
    // its batch; F of a batch of opacity 0.
    const Sphere sa = make_sphere(0.0f, 0.0f, 0.0f, 0.103f);
    const Sphere sb = make_sphere(0.2f, 0.0f, 0.0f, 0.08f);
    const Sphere sc = make_sphere(0.2f, 0.0f, -0.5f, 0.05f);
    const Sphere sd = make_sphere(-0.2f, 0.1f, 0.0f, 0.0601f);
    const Sphere se = make_sphere(-0.2f, -0.12f, 0.0f, 0.0601f);
    const Sphere sf = make_sphere(0.0f, 0.18f, 0.0f, 0.0503f);
    Scene scene;
    ParticleBatch glass;
    glass.name = "glass";
    glass.spheres = {glm::vec4(glm::vec3(sa.c), static_cast<float>(sa.r)),
                     glm::vec4(glm::vec3(sb.c), static_cast<float>(sb.r))};
    glass.coloring.color = glass_color;
    glass.opacity.opacity = a;
    scene.particles.push_back(glass);
    scene.particles.push_back(one_sphere("solid", sc, 77, solid_color));
    ParticleBatch ramp;
    ramp.name = "ramp";
    ramp.spheres = {glm::vec4(glm::vec3(sd.c), static_cast<float>(sd.r)),
                    glm::vec4(glm::vec3(se.c), static_cast<float>(se.r))};
    ramp.ids = {kBigId, kBigId + 1};
    ramp.coloring.color = solid_color;
    ramp.opacity.scalar = {0.0f, 1.0f};
    ramp.opacity.mapping = {0.0f, 1.0f, 0.0f, 1.0f};
    scene.particles.push_back(ramp);
    ParticleBatch invisible = one_sphere("invisible", sf, 3, solid_color);
    invisible.opacity.opacity = 0.0f;
    scene.particles.push_back(invisible);
    ASSERT_EQ(shading::item_opacity(scene.particles[2].opacity, 0), 0.0f);

    const CameraFrame f = camera_frame(camera, w, h);
    const glm::vec3 n = -f.forward;
    const auto dirs = shading::light_directions(scene.lights, f);
    const glm::vec3 c_glass = shading::shade(glass_color, n, n, dirs, scene.lights);
    const glm::vec3 c_solid = shading::shade(solid_color, n, n, dirs, scene.lights);
    const glm::vec3 bg = scene.background;

    OpenGLRenderer r;
    r.set_scene(scene);
    for (const char* mode : kModes) {
        SCOPED_TRACE(mode);
        const std::string m(mode);
        const Framebuffer fb = render(r, camera, settings(w, h, mode));
        const float tol = m == "sprite" ? 2e-3f : 1e-5f;
        // A's centre: over the white background.
        const std::size_t ca = g.index(32, 24);
        const glm::vec3 want_a = a * c_glass + (1.0f - a) * bg;
        EXPECT_NEAR(fb.rgba[4 * ca], want_a.x, tol);
        EXPECT_NEAR(fb.rgba[4 * ca + 1], want_a.y, tol);
        EXPECT_NEAR(fb.rgba[4 * ca + 2], want_a.z, tol);
        EXPECT_NEAR(fb.rgba[4 * ca + 3], a, 1e-6f);
        EXPECT_EQ(fb.object[ca], kNoObject);
        EXPECT_EQ(fb.id[ca], 0u);
        EXPECT_EQ(fb.depth[ca], kInf);
        // B's centre: over C, which owns the pixel.
        const std::size_t cb = g.index(52, 24);
        const glm::vec3 want_b = a * c_glass + (1.0f - a) * c_solid;
        EXPECT_NEAR(fb.rgba[4 * cb], want_b.x, tol);
        EXPECT_NEAR(fb.rgba[4 * cb + 1], want_b.y, tol);
        EXPECT_NEAR(fb.rgba[4 * cb + 2], want_b.z, tol);
        EXPECT_NEAR(fb.rgba[4 * cb + 3], 1.0f, 1e-6f);
        EXPECT_EQ(fb.object[cb], 2u);
        EXPECT_EQ(fb.id[cb], 77u);
        const float c_depth = m == "exact" ? 2.45f : 2.5f;
        EXPECT_NEAR(fb.depth[cb], c_depth, 1e-5f * c_depth);
        // Everywhere: A's disc has alpha a and no object; D's and F's discs are background;
        // E is drawn, pixel for pixel.
        std::size_t a_pixels = 0, a_wrong = 0, hidden_wrong = 0, e_pixels = 0, e_wrong = 0;
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                const std::size_t i = g.index(x, y);
                const Inside in_a = inside(g, x, y, sa);
                if (in_a == Inside::yes) {
                    ++a_pixels;
                    a_wrong += fb.object[i] != kNoObject || fb.depth[i] != kInf ||
                                       std::abs(fb.rgba[4 * i + 3] - a) > 1e-6f
                                   ? 1
                                   : 0;
                }
                if (inside(g, x, y, sd) != Inside::no || inside(g, x, y, sf) != Inside::no) {
                    hidden_wrong += fb.object[i] != kNoObject || fb.depth[i] != kInf ||
                                            fb.id[i] != 0 || rgb_at(fb, i) != bg ||
                                            fb.rgba[4 * i + 3] != 0.0f
                                        ? 1
                                        : 0;
                }
                const Inside in_e = inside(g, x, y, se);
                if (in_e == Inside::yes) {
                    ++e_pixels;
                    e_wrong += fb.object[i] != 3u || fb.id[i] != kBigId + 1 ? 1 : 0;
                } else if (in_e == Inside::no) {
                    e_wrong += fb.object[i] == 3u ? 1 : 0;
                }
            }
        }
        EXPECT_GT(a_pixels, 300u);
        EXPECT_EQ(a_wrong, 0u);
        EXPECT_EQ(hidden_wrong, 0u);
        EXPECT_GT(e_pixels, 100u);
        EXPECT_EQ(e_wrong, 0u);
    }
}

// ---- Errors ----

TEST_F(OpenGLRendererTest, RefusesWhatItCannotDraw) {
    OpenGLRenderer r;
    const Camera camera = ortho_down(48, 0.01);
    RenderSettings s = settings(64, 48, "exact");
    Framebuffer fb;
    try {
        r.render(camera, s, fb);
        ADD_FAILURE() << "render before set_scene was accepted";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("set_scene"), std::string::npos) << e.what();
    }
    EXPECT_THROW(r.draw(camera, s), ValueError);

    Scene scene;
    scene.particles.push_back(one_sphere("one", {{0, 0, 0}, 0.1}, 1, {0.5f, 0.5f, 0.5f}));
    r.set_scene(scene);
    s.mode = "bogus";
    try {
        r.render(camera, s, fb);
        ADD_FAILURE() << "mode 'bogus' was accepted";
    } catch (const ValueError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("bogus"), std::string::npos) << what;
        EXPECT_NE(what.find("sprite, flat, exact"), std::string::npos) << what;
    }
    s.mode = "exact";
    s.quality = Quality::reference;
    try {
        r.render(camera, s, fb);
        ADD_FAILURE() << "reference quality was accepted";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("embree"), std::string::npos) << e.what();
    }
    s.quality = Quality::interactive;
    s.width = 0;
    EXPECT_THROW(r.render(camera, s, fb), ValueError);
    // After the refusals it still draws.
    s.width = 64;
    r.render(camera, s, fb);
    EXPECT_EQ(fb.object[fb.index(32, 24)], 1u);

    EXPECT_THROW(OpenGLRenderer(0), ValueError);
    EXPECT_THROW(OpenGLRenderer((std::size_t{1} << 30) + 1), ValueError);

    // The registry makes the same backend.
    const auto named = create_renderer("opengl");
    EXPECT_EQ(named->name(), "opengl");
    EXPECT_TRUE(named->capabilities().id_buffer);
    EXPECT_TRUE(named->capabilities().transparency);
    EXPECT_FALSE(named->capabilities().shadows);
}

// ---- Several renderers, draw() and profiling ----

TEST_F(OpenGLRendererTest, TwoRenderersAtOnceAndOneOutlivesTheOther) {
    constexpr int w = 65, h = 49;
    const Camera camera = ortho_down(h, 0.01);
    const Sphere s1 = make_sphere(-0.1f, 0.05f, 0.0f, 0.0712f);
    const Sphere s2 = make_sphere(0.12f, -0.03f, 0.1f, 0.0833f);
    Scene one, two;
    one.particles.push_back(one_sphere("one", s1, kBigId, {0.9f, 0.9f, 0.2f}));
    two.particles.push_back(one_sphere("two", s2, kBigId + 99, {0.2f, 0.9f, 0.9f}));
    const Grid g(camera, w, h);
    const std::size_t want1 = analytic_coverage(g, s1);
    const std::size_t want2 = analytic_coverage(g, s2);
    auto first = std::make_unique<OpenGLRenderer>();
    OpenGLRenderer second;
    first->set_scene(one);
    second.set_scene(two);
    const auto check = [&](OpenGLRenderer& r, const Scene& scene, const Sphere& s, std::uint64_t id,
                           std::size_t want) {
        const Framebuffer fb = render(r, camera, settings(w, h, "exact"));
        const auto covered = check_opaque_spheres(
            fb, scene, camera, {{s, 1u, id, scene.particles[0].coloring.color}}, "exact");
        EXPECT_EQ(covered[0], want);
        return fb;
    };
    const Framebuffer a1 = check(*first, one, s1, kBigId, want1);
    const Framebuffer b1 = check(second, two, s2, kBigId + 99, want2);
    const Framebuffer a2 = check(*first, one, s1, kBigId, want1);
    EXPECT_EQ(differences(a1, a2), "");
    first.reset();
    const Framebuffer b2 = check(second, two, s2, kBigId + 99, want2);
    EXPECT_EQ(differences(b1, b2), "");
    // A new one after the first is gone, and the second still after that.
    OpenGLRenderer third;
    third.set_scene(one);
    const Framebuffer a3 = check(third, one, s1, kBigId, want1);
    EXPECT_EQ(differences(a1, a3), "");
    const Framebuffer b3 = check(second, two, s2, kBigId + 99, want2);
    EXPECT_EQ(differences(b1, b3), "");
}

TEST_F(OpenGLRendererTest, DrawAndProfiledFramesMatchTheRender) {
    constexpr int w = 65, h = 49;
    const Camera camera = ortho_down(h, 0.01);
    Scene scene;
    ParticleBatch b;
    b.name = "two";
    b.spheres = {{-0.1f, 0.0f, 0.0f, 0.07f}, {0.1f, 0.0f, 0.0f, 0.07f}};
    b.opacity.scalar = {1.0f, 0.5f};
    b.opacity.mapping = {0.0f, 1.0f, 0.0f, 1.0f};
    scene.particles.push_back(b);
    OpenGLRenderer r;
    r.set_scene(scene);
    for (const char* mode : kModes) {
        SCOPED_TRACE(mode);
        const Framebuffer plain = render(r, camera, settings(w, h, mode));
        EXPECT_TRUE(r.last_frame_passes().empty());
        r.draw(camera, settings(w, h, mode));
        r.set_profiling(true);
        const Framebuffer profiled = render(r, camera, settings(w, h, mode));
        const auto passes = r.last_frame_passes();
        r.set_profiling(false);
        EXPECT_EQ(differences(plain, profiled), "");
        EXPECT_FALSE(passes.empty());
        for (const auto& [name, ms] : passes) {
            EXPECT_FALSE(name.empty());
            EXPECT_GE(ms, 0.0) << name;
        }
        EXPECT_GE(r.stats().sort_seconds, 0.0);
    }
}

}  // namespace
// A camera inside a sphere sees the sphere's far side, as Embree (whose rays start at t = 0)
// does: the ray's first root at or beyond the eye, and in perspective the whole image as the
// bounds of a sphere that reaches the eye plane. Both projections, all modes, held to Embree.
TEST_F(OpenGLRendererTest, AnEyeInsideASphereSeesItsFarSideAsEmbreeDoes) {
    for (const Projection projection : {Projection::orthographic, Projection::perspective}) {
        SCOPED_TRACE(projection == Projection::orthographic ? "orthographic" : "perspective");
        Scene scene;
        ParticleBatch b;
        b.name = "around the eye";
        b.spheres = {
            glm::vec4(0.0f, 0.0f, projection == Projection::orthographic ? 2.0f : 1.95f, 0.1f),
            glm::vec4(0.15f, 0.0f, 0.0f, 0.05f)};
        b.ids = {kBigId, kBigId + 1};
        b.coloring.colors = {glm::vec3(0.9f, 0.2f, 0.1f), glm::vec3(0.1f, 0.3f, 0.9f)};
        scene.particles.push_back(b);
        const Camera camera = looking_down(projection, 0.49f, 60.0f);
        const Framebuffer reference = embree_render(scene, camera, 195, 147);
        std::size_t near_sphere = 0;
        for (std::size_t i = 0; i < reference.pixel_count(); ++i) {
            near_sphere += reference.id[i] == kBigId ? 1 : 0;
        }
        ASSERT_GT(near_sphere, 2700u) << "Embree sees the sphere around the eye";
        OpenGLRenderer gl;
        gl.set_scene(scene);
        for (const std::string mode : {"exact", "flat", "sprite"}) {
            SCOPED_TRACE(mode);
            const Framebuffer got = render(gl, camera, settings(195, 147, mode));
            const auto c = compare_framebuffers(reference, got, CompareThresholds{});
            EXPECT_LE(c.id_mismatch_share, 0.005) << c.id_mismatch_pixels << " pixels differ";
            if (mode == "exact") {
                EXPECT_LE(c.depth_error_p99, 1e-4);
            }
        }
    }
}

}  // namespace granary::render
