// The agreement harness against analytic truth (ambiguity of spheres and planes on the view axis,
// dilation, masked ID counts), its scenes against the Embree backend, and the whole comparison
// run Embree against Embree, which must agree exactly.
#include "tests/render/agreement_scenes.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <set>

#include "backends/registry.h"
#include "core/error.h"
#include "tests/support/scratch.h"
#include "tools/generate/random.h"

namespace granary::testing {
namespace {

using render::Camera;
using render::Framebuffer;
using render::Scene;

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::size_t count_set(const std::vector<std::uint8_t>& mask) {
    return static_cast<std::size_t>(std::count(mask.begin(), mask.end(), 1));
}

// ---- Analytic set-ups: a camera on +z looking at the origin, up +y ----

constexpr int kSize = 96;

Camera ortho_on_axis(float height) {
    Camera c;
    c.projection = render::Projection::orthographic;
    c.eye = {0.0f, 0.0f, 5.0f};
    c.look_at = {0.0f, 0.0f, 0.0f};
    c.up = {0.0f, 1.0f, 0.0f};
    c.ortho_height = height;
    c.auto_fit = false;
    return c;
}

Camera perspective_on_axis(float fov_y_degrees) {
    Camera c = ortho_on_axis(1.0f);
    c.projection = render::Projection::perspective;
    c.fov_y_degrees = fov_y_degrees;
    return c;
}

// Normalised device coordinates of pixel centre (x, y) of a kSize x kSize image.
double ndc_x(int x) {
    return 2.0 * (x + 0.5) / kSize - 1.0;
}
double ndc_y(int y) {
    return 1.0 - 2.0 * (y + 0.5) / kSize;
}
// Orthographic: distance of the pixel's ray from the view axis.
double ortho_rho(const Camera& c, int x, int y) {
    const double h = c.ortho_height / 2.0;
    return std::hypot(ndc_x(x) * h, ndc_y(y) * h);
}
// Perspective: tangent of the angle between the pixel's ray and the view axis.
double tan_theta(const Camera& c, int x, int y) {
    const double t = std::tan(c.fov_y_degrees * std::numbers::pi / 360.0);
    return std::hypot(ndc_x(x) * t, ndc_y(y) * t);
}

render::ParticleBatch spheres(std::vector<glm::vec4> s) {
    render::ParticleBatch b;
    b.name = "spheres";
    b.spheres = std::move(s);
    return b;
}

// Two triangles covering the square |x|, |y| <= half at height z.
render::TriangleMesh plane_at(float z, float half, float opacity = 1.0f) {
    render::TriangleMesh m;
    m.name = "plane";
    m.vertices = {{-half, -half, z}, {half, -half, z}, {half, half, z}, {-half, half, z}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    m.opacity = opacity;
    return m;
}

// Checks `mask` against `truth(x, y)`, skipping pixels for which it returns nullopt (those too
// near a boundary for float rounding to settle); returns how many pixels were true.
template <typename Truth>
std::size_t expect_mask(const std::vector<std::uint8_t>& mask, Truth truth) {
    std::size_t set = 0, mismatches = 0;
    for (int y = 0; y < kSize; ++y) {
        for (int x = 0; x < kSize; ++x) {
            const std::optional<bool> want = truth(x, y);
            if (!want) {
                continue;
            }
            set += *want ? 1 : 0;
            if ((mask[static_cast<std::size_t>(y) * kSize + x] != 0) != *want && ++mismatches < 5) {
                ADD_FAILURE() << "pixel (" << x << ", " << y << "): mask "
                              << int{mask[static_cast<std::size_t>(y) * kSize + x]} << ", expected "
                              << *want;
            }
        }
    }
    EXPECT_EQ(mismatches, 0u);
    return set;
}

// Outside [lo, hi] margins, the truth; inside, none.
std::optional<bool> clear_of(double v, std::initializer_list<double> boundaries, bool truth) {
    for (const double b : boundaries) {
        if (std::abs(v - b) < 1e-4) {
            return std::nullopt;
        }
    }
    return truth;
}

TEST(AmbiguousPixels, InterpenetratingSpheresOrthographic) {
    // Unit spheres at depth 5 and 6.5 along the axis: a ray at distance rho crosses each over
    // 2 sqrt(1 - rho^2), so the intervals overlap where 2 sqrt(1 - rho^2) > 1.5, i.e. rho <
    // sqrt(1 - 0.75^2); between that and 1 both are hit but one after the other.
    Scene scene;
    scene.particles.push_back(spheres({{0, 0, 0, 1}, {0, 0, -1.5f, 1}}));
    const Camera camera = ortho_on_axis(3.0f);
    const auto mask = ambiguous_pixels(scene, camera, kSize, kSize);
    const double overlap = std::sqrt(1.0 - 0.75 * 0.75);
    std::size_t sequential = 0;
    const std::size_t ambiguous = expect_mask(mask, [&](int x, int y) {
        const double rho = ortho_rho(camera, x, y);
        sequential += rho > overlap && rho < 1.0 ? 1 : 0;
        return clear_of(rho, {overlap, 1.0}, rho < overlap);
    });
    EXPECT_GT(ambiguous, 1000u);   // pi (0.66 / 3 * 96)^2 = 1400
    EXPECT_GT(sequential, 1000u);  // both covered, not ambiguous
}

TEST(AmbiguousPixels, SphereInsideASpherePerspective) {
    // B lies inside A, so wherever B is hit its interval lies inside A's: ambiguous exactly on
    // B's disc (angular radius asin(r / distance)); A alone elsewhere.
    Scene scene;
    scene.particles.push_back(spheres({{0, 0, 0, 1}, {0, 0, 0.2f, 0.4f}}));
    const Camera camera = perspective_on_axis(30.0f);
    const auto mask = ambiguous_pixels(scene, camera, kSize, kSize);
    const double b_edge = std::tan(std::asin(0.4 / 4.8));
    const double a_edge = std::tan(std::asin(1.0 / 5.0));
    std::size_t a_only = 0;
    const std::size_t ambiguous = expect_mask(mask, [&](int x, int y) {
        const double t = tan_theta(camera, x, y);
        a_only += t > b_edge && t < a_edge ? 1 : 0;
        return clear_of(t, {b_edge}, t < b_edge);
    });
    EXPECT_GT(ambiguous, 300u);
    EXPECT_GT(a_only, 1000u);
}

TEST(AmbiguousPixels, SpheresApartInDepthNeverAre) {
    // A small sphere well in front of a large one: many rays meet both, never overlapping.
    Scene scene;
    scene.particles.push_back(spheres({{0, 0, 0, 0.5f}, {0, 0, -3, 1.5f}}));
    for (const Camera& camera : {perspective_on_axis(40.0f), ortho_on_axis(4.0f)}) {
        const auto mask = ambiguous_pixels(scene, camera, kSize, kSize);
        EXPECT_EQ(count_set(mask), 0u);
        // Both are really hit: the harness's first hit is the small one on its disc.
        const auto hits = first_opaque_hits(scene, camera, kSize, kSize);
        std::size_t front = 0;
        for (const PixelHit& h : hits) {
            front += h.object == 1 && h.id == 0 ? 1 : 0;
        }
        EXPECT_GT(front, 200u);
    }
}

TEST(AmbiguousPixels, SphereCuttingAPlaneOrthographic) {
    // The plane z = 0 cuts the sphere (centre z = 0.3, r = 0.5) in a disc of radius 0.4: there
    // the plane's hit lies inside the sphere's interval; in the ring 0.4 < rho < 0.5 the ray
    // leaves the sphere before it meets the plane.
    Scene scene;
    scene.particles.push_back(spheres({{0, 0, 0.3f, 0.5f}}));
    scene.meshes.push_back(plane_at(0.0f, 2.0f));
    const Camera camera = ortho_on_axis(1.5f);
    const auto mask = ambiguous_pixels(scene, camera, kSize, kSize);
    std::size_t ring = 0;
    const std::size_t ambiguous = expect_mask(mask, [&](int x, int y) {
        const double rho = ortho_rho(camera, x, y);
        ring += rho > 0.4 && rho < 0.5 ? 1 : 0;
        return clear_of(rho, {0.4}, rho < 0.4);
    });
    EXPECT_GT(ambiguous, 1500u);  // pi (0.4 / 1.5 * 96)^2 = 2060
    EXPECT_GT(ring, 500u);
}

TEST(AmbiguousPixels, SphereCentredOnAPlanePerspective) {
    // The plane through the centre: the ray meets the plane inside the sphere where the plane's
    // point (at lateral distance 5 tan theta) is within r = 0.5, i.e. tan theta < 0.1.
    Scene scene;
    scene.particles.push_back(spheres({{0, 0, 0, 0.5f}}));
    scene.meshes.push_back(plane_at(0.0f, 3.0f));
    const Camera camera = perspective_on_axis(20.0f);
    const auto mask = ambiguous_pixels(scene, camera, kSize, kSize);
    const std::size_t ambiguous = expect_mask(mask, [&](int x, int y) {
        const double t = tan_theta(camera, x, y);
        return clear_of(t, {0.1}, t < 0.1);
    });
    EXPECT_GT(ambiguous, 1000u);
}

TEST(AmbiguousPixels, HiddenOrInvisibleItemsDoNotCount) {
    // The interpenetrating pair of the first test, behind an opaque plane: hidden; behind a
    // translucent one: still ambiguous; with one of the two at opacity 0: nothing to confuse.
    Scene scene;
    scene.particles.push_back(spheres({{0, 0, 0, 1}, {0, 0, -1.5f, 1}}));
    const Camera camera = ortho_on_axis(3.0f);
    const std::size_t alone = count_set(ambiguous_pixels(scene, camera, kSize, kSize));
    ASSERT_GT(alone, 1000u);

    scene.meshes.push_back(plane_at(2.0f, 4.0f));
    EXPECT_EQ(count_set(ambiguous_pixels(scene, camera, kSize, kSize)), 0u);
    scene.meshes[0].opacity = 0.5f;
    EXPECT_EQ(count_set(ambiguous_pixels(scene, camera, kSize, kSize)), alone);

    scene.meshes.clear();
    scene.particles[0].opacity.scalar = {1.0f, 0.0f};  // through the identity ramp
    EXPECT_EQ(count_set(ambiguous_pixels(scene, camera, kSize, kSize)), 0u);
}

// The brute-force truth the screen binning must reproduce: every pixel against every item.
std::vector<std::uint8_t> brute_force_mask(const Scene& scene, const Camera& camera, int w, int h) {
    const glm::dvec3 eye(camera.eye);
    const glm::dvec3 fwd = glm::normalize(glm::dvec3(camera.look_at) - eye);
    const glm::dvec3 right = glm::normalize(glm::cross(fwd, glm::dvec3(camera.up)));
    const glm::dvec3 up = glm::cross(right, fwd);
    const double hh = std::tan(camera.fov_y_degrees * std::numbers::pi / 360.0);
    const double hw = hh * w / h;
    std::vector<std::uint8_t> mask(static_cast<std::size_t>(w) * h, 0);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const glm::dvec3 d = glm::normalize(fwd + (2.0 * (x + 0.5) / w - 1.0) * hw * right +
                                                (1.0 - 2.0 * (y + 0.5) / h) * hh * up);
            std::vector<std::pair<double, double>> hits;  // sphere intervals, all opaque here
            for (const glm::vec4& s : scene.particles[0].spheres) {
                const glm::dvec3 oc = eye - glm::dvec3(glm::vec3(s));
                const double b = glm::dot(d, oc);
                const double disc = b * b - (glm::dot(oc, oc) - double{s.w} * s.w);
                if (disc > 0.0 && -b + std::sqrt(disc) > 0.0) {
                    hits.emplace_back(std::max(0.0, -b - std::sqrt(disc)), -b + std::sqrt(disc));
                }
            }
            std::sort(hits.begin(), hits.end());
            // All opaque: only the nearest sphere and one that enters before it ends count.
            const bool overlap = hits.size() >= 2 && hits[1].first < hits[0].second;
            mask[static_cast<std::size_t>(y) * w + x] = overlap ? 1 : 0;
        }
    }
    return mask;
}

TEST(AmbiguousPixels, ScreenBinningMatchesBruteForce) {
    // Random opaque spheres around a camera inside the cloud: some straddle the plane of the
    // eye, some lie behind it, some off screen.
    generate::Random random(5);
    Scene scene;
    std::vector<glm::vec4> s;
    for (int i = 0; i < 500; ++i) {
        const glm::vec3 c(static_cast<float>(random.uniform(-1, 1)),
                          static_cast<float>(random.uniform(-1, 1)),
                          static_cast<float>(random.uniform(-1, 1)));
        const auto r = static_cast<float>(random.uniform(0.02, 0.15));
        if (glm::length(c - glm::vec3(0.0f, 0.0f, 0.6f)) > r + 0.01f) {
            s.emplace_back(c, r);  // the eye stays outside every sphere
        }
    }
    scene.particles.push_back(spheres(std::move(s)));
    Camera camera = perspective_on_axis(60.0f);
    camera.eye = {0.0f, 0.0f, 0.6f};
    const int w = 120, h = 90;
    const auto got = ambiguous_pixels(scene, camera, w, h);
    const auto want = brute_force_mask(scene, camera, w, h);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
        differ += got[i] != want[i] ? 1 : 0;
    }
    EXPECT_EQ(differ, 0u);
    EXPECT_GT(count_set(want), 300u);
}

TEST(AmbiguousPixels, TenThousandSpheresQuickly) {
    // O(pixels x spheres near each pixel): 10^4 spheres at 256 x 192 take milliseconds.
    generate::Random random(9);
    Scene scene;
    std::vector<glm::vec4> s;
    for (int i = 0; i < 10000; ++i) {
        s.emplace_back(static_cast<float>(random.uniform(-1, 1)),
                       static_cast<float>(random.uniform(-1, 1)),
                       static_cast<float>(random.uniform(-1, 1)),
                       static_cast<float>(random.uniform(0.01, 0.05)));
    }
    scene.particles.push_back(spheres(std::move(s)));
    Camera camera = perspective_on_axis(40.0f);
    camera = render::fit_camera(camera, scene.bounds(), 256, 192);
    const auto start = std::chrono::steady_clock::now();
    const auto mask = ambiguous_pixels(scene, camera, 256, 192);
    const double took = seconds_since(start);
    std::printf("10^4 spheres at 256 x 192: %.3f s, %zu ambiguous pixels\n", took, count_set(mask));
    EXPECT_GT(count_set(mask), 1000u);
    EXPECT_LT(took, 10.0);  // loose: sanitizer builds are slow; brute force is ~100x more work
}

TEST(AmbiguousPixels, RefusesTubesAndBadSizes) {
    Scene scene;
    scene.tubes.emplace_back();
    EXPECT_THROW((void)ambiguous_pixels(scene, ortho_on_axis(1.0f), 8, 8), ValueError);
    EXPECT_THROW((void)ambiguous_pixels(Scene{}, ortho_on_axis(1.0f), 0, 8), ValueError);
}

TEST(Dilate, ASinglePixelBecomesADisc) {
    const int w = 9, h = 7;
    std::vector<std::uint8_t> mask(w * h, 0);
    mask[3 * w + 4] = 1;
    EXPECT_EQ(dilate(mask, w, h, 0), mask);
    for (const int radius : {1, 2, 3}) {
        const auto d = dilate(mask, w, h, radius);
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                const int dx = x - 4, dy = y - 3;
                EXPECT_EQ(d[static_cast<std::size_t>(y) * w + x],
                          dx * dx + dy * dy <= radius * radius)
                    << "radius " << radius << " at (" << x << ", " << y << ")";
            }
        }
    }
    EXPECT_EQ(count_set(dilate(mask, w, h, 1)), 5u);
    EXPECT_EQ(count_set(dilate(mask, w, h, 2)), 13u);
}

TEST(Dilate, ClipsAtTheBorderAndChecksSizes) {
    const int w = 5, h = 4;
    std::vector<std::uint8_t> mask(w * h, 0);
    mask[0] = 1;  // the top-left corner
    const auto d = dilate(mask, w, h, 2);
    // (0,0) (1,0) (2,0) (0,1) (1,1) (0,2): the quarter of the radius-2 disc inside the image.
    EXPECT_EQ(count_set(d), 6u);
    EXPECT_EQ(d[1 * w + 1], 1);
    EXPECT_EQ(d[2 * w + 1], 0);
    EXPECT_THROW((void)dilate(mask, 4, 4, 1), ValueError);
    EXPECT_THROW((void)dilate(mask, w, h, -1), ValueError);
}

Framebuffer hand_made(std::vector<std::uint32_t> object, std::vector<std::uint64_t> id) {
    Framebuffer fb(4, 2);
    fb.object = std::move(object);
    fb.id = std::move(id);
    fb.scene_diagonal = 1.0f;
    return fb;
}

TEST(MaskedIdAgreement, CountsCoveredAndMismatchedPixelsInsideAndOutside) {
    // Pixel by pixel: same, other id, other object, covered in a only, covered in b only,
    // neither, same, same (a 64-bit id that differs only in its top bit counts as different).
    const std::uint64_t big = 0x8000000000000005ull;
    const Framebuffer a = hand_made({1, 1, 1, 2, 0, 0, 3, 1}, {7, 7, 7, 4, 0, 0, 9, big});
    const Framebuffer b = hand_made({1, 1, 2, 0, 1, 0, 3, 1}, {7, 8, 7, 0, 3, 0, 9, 5});
    const std::vector<std::uint8_t> mask = {0, 1, 0, 1, 0, 1, 1, 0};
    const MaskedIdAgreement m = masked_id_agreement(a, b, mask);
    EXPECT_EQ(m.covered_outside, 4u);     // pixels 0, 2, 4, 7
    EXPECT_EQ(m.mismatched_outside, 3u);  // 2 (object), 4 (b only), 7 (top bit)
    EXPECT_EQ(m.covered_inside, 3u);      // pixels 1, 3, 6 (5 is covered in neither)
    EXPECT_EQ(m.mismatched_inside, 2u);   // 1 (id), 3 (a only)

    const std::vector<std::uint8_t> none(8, 0);
    const MaskedIdAgreement all = masked_id_agreement(a, b, none);
    EXPECT_EQ(all.covered_outside, 7u);
    EXPECT_EQ(all.mismatched_outside, 5u);
    EXPECT_EQ(all.covered_inside, 0u);

    EXPECT_THROW((void)masked_id_agreement(a, b, std::vector<std::uint8_t>(7, 0)), ValueError);
    EXPECT_THROW((void)masked_id_agreement(a, Framebuffer(2, 4), none), ValueError);
}

// Width and height from a PNG's IHDR chunk, and its colour type.
struct PngHeader {
    std::uint32_t width = 0, height = 0;
    int color_type = -1;
};
PngHeader read_png_header(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    unsigned char b[26] = {};
    in.read(reinterpret_cast<char*>(b), sizeof b);
    PngHeader h;
    if (!in || b[0] != 0x89 || b[1] != 'P' || b[12] != 'I' || b[15] != 'R') {
        return h;
    }
    auto be = [&](int k) {
        return (std::uint32_t{b[k]} << 24) | (std::uint32_t{b[k + 1]} << 16) |
               (std::uint32_t{b[k + 2]} << 8) | std::uint32_t{b[k + 3]};
    };
    h.width = be(16);
    h.height = be(20);
    h.color_type = b[25];
    return h;
}

TEST(WriteComparisonImages, WritesThreePicturesOfTheFramebufferSize) {
    Framebuffer a(6, 3), b(6, 3);
    for (std::size_t i = 0; i < a.pixel_count(); ++i) {
        a.rgba[4 * i] = 0.5f;
        a.rgba[4 * i + 3] = 1.0f;
    }
    b = a;
    b.object[4] = 1;
    const auto dir = scratch_path("agreement");
    EXPECT_EQ(write_comparison_images(dir, "case", a, b), dir);
    for (const char* suffix : {"-reference.png", "-rendered.png", "-diff.png"}) {
        const PngHeader h = read_png_header(dir / (std::string("case") + suffix));
        EXPECT_EQ(h.width, 6u) << suffix;
        EXPECT_EQ(h.height, 3u) << suffix;
        EXPECT_EQ(h.color_type, 2) << suffix;  // 8-bit RGB
    }
    EXPECT_THROW((void)write_comparison_images(dir, "sizes", a, Framebuffer(3, 6)), ValueError);
}

// ---- The six scenes, rendered by the Embree reference ----

std::unique_ptr<render::Renderer> embree() {
    return render::create_renderer("embree");
}

TEST(AgreementScenes, AreTheSixOfTheValidationAndValid) {
    const auto scenes = agreement_scenes();
    const std::vector<std::string> names = {"ribbon-blender",   "dense-overlap",
                                            "spheres-cut-mesh", "perspective-close-up",
                                            "orthographic",     "transparency"};
    ASSERT_EQ(scenes.size(), names.size());
    EXPECT_EQ(agreement_scene_names(), names);
    for (std::size_t k = 0; k < scenes.size(); ++k) {
        const AgreementScene& s = scenes[k];
        SCOPED_TRACE(s.name);
        EXPECT_EQ(s.name, names[k]);
        EXPECT_TRUE(!s.name.empty() && std::all_of(s.name.begin(), s.name.end(), [](char c) {
            return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-';
        })) << "a file-name safe name";
        EXPECT_NO_THROW(s.scene.validate());
        EXPECT_NO_THROW((void)render::camera_frame(s.camera, s.width, s.height));
        EXPECT_FALSE(s.camera.auto_fit);
        EXPECT_GE(s.width, 192);
        EXPECT_LE(s.width, 256);
        EXPECT_GE(s.height, 144);
        EXPECT_LE(s.height, 192);
        std::size_t particles = 0;
        for (const auto& b : s.scene.particles) {
            particles += b.size();
        }
        EXPECT_GT(particles, 5u);
        EXPECT_LE(particles, 5000u);
    }
    EXPECT_EQ(agreement_scene("orthographic").camera.projection, render::Projection::orthographic);
    EXPECT_THROW((void)agreement_scene("nope"), ValueError);
}

TEST(AgreementScenes, RibbonBlenderIsTheGeneratedCase) {
    const AgreementScene s = agreement_scene("ribbon-blender");
    ASSERT_EQ(s.scene.particles.size(), 1u);
    const auto& b = s.scene.particles[0];
    EXPECT_EQ(b.size(), 5000u);
    // Ids of the generator (1 … n), radius 3 mm, speed through viridis from 0 to the fastest.
    EXPECT_EQ(std::set<std::uint64_t>(b.ids.begin(), b.ids.end()).size(), b.size());
    EXPECT_EQ(*std::min_element(b.ids.begin(), b.ids.end()), 1u);
    for (const glm::vec4& sp : b.spheres) {
        ASSERT_FLOAT_EQ(sp.w, 0.003f);
    }
    EXPECT_EQ(b.coloring.mapping.colormap, "viridis");
    const auto [slowest, fastest] =
        std::minmax_element(b.coloring.scalar.begin(), b.coloring.scalar.end());
    EXPECT_FLOAT_EQ(b.coloring.mapping.lo, *slowest);
    EXPECT_FLOAT_EQ(b.coloring.mapping.hi, *fastest);
    // A range, not a step (lo == hi): the shell drifts at one speed, the core turns as well.
    EXPECT_LT(*slowest, *fastest);
    EXPECT_GE(std::set<float>(b.coloring.scalar.begin(), b.coloring.scalar.end()).size(), 3u);
    std::vector<std::string> meshes;
    for (const auto& m : s.scene.meshes) {
        meshes.push_back(m.name);
        EXPECT_EQ(m.opacity, 1.0f);
    }
    EXPECT_EQ(meshes,
              (std::vector<std::string>{"trough", "outer_ribbon", "inner_ribbon", "shaft"}));
    // Quads became two triangles each: the trough has 48 x 20 + 2 x 20 x 8 + 2 x 24 x 12 quads.
    EXPECT_EQ(s.scene.meshes[0].triangles.size(), 2u * (48 * 20 + 2 * 20 * 8 + 2 * 24 * 12));
    EXPECT_EQ(s.scene.meshes[1].triangles.size(), 2u * 240 * 3);
}

struct Rendered {
    AgreementScene scene;
    Framebuffer fb;
    double seconds;
};

std::vector<Rendered> render_all() {
    std::vector<Rendered> out;
    for (AgreementScene& s : agreement_scenes()) {
        out.push_back({std::move(s), {}, 0.0});
    }
    for (Rendered& r : out) {
        auto renderer = embree();
        const auto start = std::chrono::steady_clock::now();
        renderer->set_scene(r.scene.scene);
        r.fb = render_agreement_scene(*renderer, r.scene, "");
        r.seconds = seconds_since(start);
    }
    return out;
}

TEST(AgreementScenes, EmbreeSeesEachOfThem) {
    for (const Rendered& r : render_all()) {
        SCOPED_TRACE(r.scene.name);
        const Framebuffer& fb = r.fb;
        ASSERT_EQ(fb.width, r.scene.width);
        ASSERT_EQ(fb.height, r.scene.height);
        EXPECT_FLOAT_EQ(fb.scene_diagonal, r.scene.scene.bounds().diagonal());
        std::size_t covered = 0, translucent = 0, wide = 0;
        std::set<std::uint32_t> objects;
        for (std::size_t i = 0; i < fb.pixel_count(); ++i) {
            covered += fb.covered(i) ? 1 : 0;
            const float a = fb.rgba[4 * i + 3];
            translucent += a > 0.0f && a < 1.0f ? 1 : 0;
            wide += fb.object[i] == 1 && fb.id[i] > 0xFFFFFFFFull ? 1 : 0;
            objects.insert(fb.object[i]);
        }
        const double share = static_cast<double>(covered) / static_cast<double>(fb.pixel_count());
        const auto mask = ambiguous_pixels(r.scene.scene, r.scene.camera, fb.width, fb.height);
        const double ambiguous =
            static_cast<double>(count_set(mask)) / static_cast<double>(fb.pixel_count());
        std::printf(
            "%-22s %3d x %3d: Embree %.3f s, covered %.1f%%, translucent %.1f%%, "
            "ambiguous %.1f%%\n",
            r.scene.name.c_str(), fb.width, fb.height, r.seconds, 100.0 * share,
            100.0 * static_cast<double>(translucent) / static_cast<double>(fb.pixel_count()),
            100.0 * ambiguous);
        EXPECT_GT(share, 0.3);
        EXPECT_LT(share, 1.0);  // some background shows: the view is not inside the scene
        EXPECT_LT(r.seconds, 2.0);
        // Every opaque element is in view (translucent ones own no pixels).
        const Scene& sc = r.scene.scene;
        for (std::size_t k = 0; k < sc.particles.size(); ++k) {
            EXPECT_TRUE(objects.count(sc.object_of_particles(k))) << "particle batch " << k;
        }
        for (std::size_t k = 0; k < sc.meshes.size(); ++k) {
            EXPECT_EQ(objects.count(sc.object_of_mesh(k)), sc.meshes[k].opacity < 1.0f ? 0u : 1u)
                << "mesh " << sc.meshes[k].name;
        }
        if (r.scene.name != "ribbon-blender") {
            EXPECT_GT(wide, 0u) << "IDs above 2^32 reach the framebuffer";
        }
        if (r.scene.name == "transparency") {
            EXPECT_GT(translucent, fb.pixel_count() / 50) << "alpha strictly between 0 and 1";
            // The spheres never touch and the glass lies below them all: nothing is ambiguous.
            EXPECT_EQ(count_set(mask), 0u);
        } else {
            EXPECT_EQ(translucent, 0u);
            // The blender's spheres never touch: only the ribbons cut a few.
            EXPECT_GT(ambiguous, r.scene.name == "ribbon-blender" ? 0.0 : 0.05)
                << "the scene exercises depth-ambiguous pixels";
        }
        if (r.scene.name == "dense-overlap") {
            EXPECT_GT(ambiguous, 0.3 * share);
        }
    }
}

TEST(AgreementScenes, CloseUpHasSpheresHundredsOfPixelsAcross) {
    const auto s = agreement_scene("perspective-close-up");
    auto renderer = embree();
    renderer->set_scene(s.scene);
    const Framebuffer fb = render_agreement_scene(*renderer, s, "");
    // Horizontal extent in pixels of each sphere's visible part.
    std::map<std::uint64_t, std::pair<int, int>> extent;
    for (int y = 0; y < fb.height; ++y) {
        for (int x = 0; x < fb.width; ++x) {
            const std::size_t i = fb.index(x, y);
            if (fb.object[i] != 1) {
                continue;
            }
            auto [it, fresh] = extent.try_emplace(fb.id[i], x, x);
            it->second.first = std::min(it->second.first, x);
            it->second.second = std::max(it->second.second, x);
        }
    }
    int widest = 0, large = 0;
    for (const auto& [id, e] : extent) {
        widest = std::max(widest, e.second - e.first + 1);
        large += e.second - e.first + 1 >= 40 ? 1 : 0;
    }
    std::printf("close-up: %zu spheres visible, widest %d px, %d at least 40 px\n", extent.size(),
                widest, large);
    EXPECT_EQ(extent.size(), s.scene.particles[0].size());
    EXPECT_GE(widest, 150);
    EXPECT_GE(large, 5);
}

TEST(AgreementScenes, TransparencyHasInvisibleTranslucentAndOpaqueParticles) {
    const auto s = agreement_scene("transparency");
    const auto& b = s.scene.particles[0];
    std::size_t invisible = 0, translucent = 0, opaque = 0;
    // A ramp that is not the identity, so that a backend must apply it.
    EXPECT_NE(b.opacity.mapping.lo, 0.0f);
    EXPECT_NE(b.opacity.mapping.hi, 1.0f);
    for (std::size_t i = 0; i < b.size(); ++i) {
        // a = clamp(opacity_lo + (opacity_hi - opacity_lo) ramp(v, lo, hi), 0, 1)
        const auto& m = b.opacity.mapping;
        const float t = std::clamp((b.opacity.scalar[i] - m.lo) / (m.hi - m.lo), 0.0f, 1.0f);
        const float a = std::clamp(m.opacity_lo + (m.opacity_hi - m.opacity_lo) * t, 0.0f, 1.0f);
        invisible += a <= 0.0f ? 1 : 0;
        translucent += a > 0.0f && a < 1.0f ? 1 : 0;
        opaque += a >= 1.0f ? 1 : 0;
    }
    EXPECT_GT(invisible, b.size() / 20);
    EXPECT_GT(translucent, b.size() / 2);
    EXPECT_GT(opaque, b.size() / 10);
    // No two spheres touch (so sorting by power distance is exact along every ray).
    for (std::size_t i = 0; i < b.size(); ++i) {
        for (std::size_t j = i + 1; j < b.size(); ++j) {
            const glm::vec4 &p = b.spheres[i], &q = b.spheres[j];
            ASSERT_GT(glm::length(glm::vec3(p) - glm::vec3(q)), p.w + q.w) << i << ", " << j;
        }
    }
    // No ray saturates before its opaque hit (a rasteriser would still write the hidden ID).
    const auto hits = first_opaque_hits(s.scene, s.camera, s.width, s.height);
    EXPECT_EQ(
        std::count_if(hits.begin(), hits.end(), [](const PixelHit& h) { return h.saturated; }), 0);
}

TEST(AgreementScenes, HarnessRaysFindWhatEmbreeFinds) {
    // The harness's own first opaque hits against Embree's ID buffer: the same rays, up to the
    // rounding of float hit tests at silhouettes and triangle edges.
    for (const Rendered& r : render_all()) {
        SCOPED_TRACE(r.scene.name);
        const auto hits =
            first_opaque_hits(r.scene.scene, r.scene.camera, r.scene.width, r.scene.height);
        std::size_t differ = 0;
        for (std::size_t i = 0; i < hits.size(); ++i) {
            differ += hits[i].object != r.fb.object[i] || hits[i].id != r.fb.id[i] ? 1 : 0;
        }
        std::printf("%-22s harness and Embree differ in %zu of %zu pixels\n", r.scene.name.c_str(),
                    differ, hits.size());
        EXPECT_LE(differ, hits.size() / 2000);
    }
}

// ---- The comparison itself, Embree against Embree ----

TEST(AgreementJudge, EmbreeSinglePassesAgainstEmbreePackets) {
    for (const Rendered& r : render_all()) {
        SCOPED_TRACE(r.scene.name);
        auto renderer = embree();
        renderer->set_scene(r.scene.scene);
        const Framebuffer single = render_agreement_scene(*renderer, r.scene, "single");
        for (const AgreementLevel level : {AgreementLevel::exact, AgreementLevel::impostor}) {
            const AgreementReport report = judge_agreement(
                r.scene, level == AgreementLevel::exact ? "single" : "single-as-impostor", r.fb,
                single, level);
            std::printf("%s\n", report.summary().c_str());
            if (!report.passed()) {
                const auto dir = write_comparison_images(scratch_path("agreement"),
                                                         r.scene.name + "-single", r.fb, single);
                ADD_FAILURE() << report.summary() << "; images in " << dir.string();
            }
            EXPECT_LE(report.compare.id_mismatch_share, 1e-3);
            EXPECT_LE(report.compare.depth_error_p99, 1e-6);
            EXPECT_GE(report.compare.psnr_db, 60.0);
        }
    }
}

TEST(AgreementJudge, FailsWrongIdsOutsideTheMaskOnly) {
    // A block of wrong IDs where nothing is ambiguous fails both levels; the same number of
    // wrong IDs inside the dilated mask fails only the exact level.
    const AgreementScene s = agreement_scene("spheres-cut-mesh");
    auto renderer = embree();
    renderer->set_scene(s.scene);
    const Framebuffer ref = render_agreement_scene(*renderer, s, "");
    const auto mask = dilate(ambiguous_pixels(s.scene, s.camera, s.width, s.height), s.width,
                             s.height, kAmbiguityDilation);
    std::vector<std::size_t> inside, outside;
    for (std::size_t i = 0; i < ref.pixel_count(); ++i) {
        if (ref.covered(i)) {
            (mask[i] != 0 ? inside : outside).push_back(i);
        }
    }
    const std::size_t n = ref.pixel_count() / 50;  // 2 % of the image, > 0.5 % of the covered
    ASSERT_GT(inside.size(), n);
    ASSERT_GT(outside.size(), n);
    for (const auto* pixels : {&outside, &inside}) {
        Framebuffer got = ref;
        for (std::size_t k = 0; k < n; ++k) {
            got.id[(*pixels)[k * pixels->size() / n]] ^= 1;
        }
        const bool in_mask = pixels == &inside;
        EXPECT_FALSE(judge_agreement(s, "test", ref, got, AgreementLevel::exact).passed());
        const AgreementReport imp = judge_agreement(s, "test", ref, got, AgreementLevel::impostor);
        EXPECT_EQ(imp.passed(), in_mask) << imp.summary();
        EXPECT_EQ(imp.masked.mismatched_inside + imp.masked.mismatched_outside, n);
    }
}

TEST(AgreementJudge, ModelledImpostorsPassTheImpostorLevelOnly) {
    // Embree's picture with the IDs of flat impostors (exact silhouettes at the centre's depth,
    // as the opengl backend's flat and sprite modes draw them): their errors lie in the dilated
    // mask, so they pass the impostor level, and where spheres interpenetrate they are numerous
    // enough to fail the exact level.
    for (const Rendered& r : render_all()) {
        for (const ImpostorDepth depth : {ImpostorDepth::centre}) {
            const char* name = depth == ImpostorDepth::centre ? "centre" : "front";
            SCOPED_TRACE(r.scene.name + " " + name);
            Framebuffer got = r.fb;
            const auto hits =
                impostor_hits(r.scene.scene, r.scene.camera, got.width, got.height, depth);
            for (std::size_t i = 0; i < hits.size(); ++i) {
                got.object[i] = hits[i].object;
                got.id[i] = hits[i].id;
            }
            const AgreementReport imp =
                judge_agreement(r.scene, name, r.fb, got, AgreementLevel::impostor);
            const AgreementReport exact =
                judge_agreement(r.scene, name, r.fb, got, AgreementLevel::exact);
            std::printf("modelled impostor, %s\n", imp.summary().c_str());
            EXPECT_TRUE(imp.passed()) << imp.summary();
            if (r.scene.name == "dense-overlap" || r.scene.name == "spheres-cut-mesh") {
                EXPECT_FALSE(exact.passed()) << exact.summary();
            }
            if (r.scene.name == "transparency") {
                EXPECT_EQ(exact.compare.id_mismatch_pixels, 0u);  // nothing to confuse
            }
        }
    }
}

TEST(AgreementJudge, ExactThresholdsAreTheDefaultsExceptOffFiveForTranslucency) {
    const render::CompareThresholds defaults;
    for (const auto& s : agreement_scenes()) {
        const auto t = exact_thresholds(s);
        EXPECT_EQ(t.max_id_mismatch, 0.005);
        EXPECT_EQ(t.max_depth_p99, 1e-4);
        EXPECT_EQ(t.min_psnr_db, 35.0);
        EXPECT_EQ(t.max_off_5_share, s.name == "transparency" ? 1.0 : defaults.max_off_5_share)
            << s.name;
    }
}

}  // namespace
}  // namespace granary::testing
