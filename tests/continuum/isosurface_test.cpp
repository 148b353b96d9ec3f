// isosurface against analytic fields: the Gaussian-blurred solid fraction of a ball (its level
// ν(R) is the sphere of radius R; geometry_test_grids.h), a box of constant value whose surface
// against the background is closed with its vertices where the dual method puts them, and the
// solid fraction of a sphere of particles coarse-grained by coarse_grain().
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "core/error.h"
#include "filters/continuum/coarse_grain.h"
#include "filters/continuum/isosurface.h"
#include "filters/continuum/surface_measures.h"
#include "tests/continuum/geometry_test_grids.h"

namespace granary::continuum {
namespace {

using testing::WorldPoint;

constexpr double kH = 0.1;
constexpr double kRadius = 1.0;  // ten voxels
constexpr WorldPoint kCentre{0.013, -0.027, 0.031};
const testing::BlurredBall kBall{kCentre, kRadius, 0.15, kH};  // blurred by 1.5 voxels

double blurred_ball(double r) {
    return kBall.fraction(r);
}

double distance_to_centre(const std::array<float, 3>& p) {
    return std::hypot(p[0] - kCentre[0], p[1] - kCentre[1], p[2] - kCentre[2]);
}

grid::VoxelGrid blurred_ball_grid(int components) {
    return kBall.grid(components);
}

TEST(Isosurface, BlurredBallLevelIsTheSphereOfItsRadius) {
    const auto mesh = isosurface(blurred_ball_grid(1), float(blurred_ball(kRadius)));
    ASSERT_GT(mesh.triangles.size(), 2000U);
    ASSERT_EQ(mesh.normals.size(), mesh.vertices.size());
    double worst = 0.0;
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
        const auto& p = mesh.vertices[v];
        worst = std::max(worst, std::abs(distance_to_centre(p) - kRadius));
        // Normals point out of the ball, to lower ν.
        const double r = distance_to_centre(p);
        const auto& n = mesh.normals[v];
        const double outward =
            (n[0] * (p[0] - kCentre[0]) + n[1] * (p[1] - kCentre[1]) + n[2] * (p[2] - kCentre[2])) /
            r;
        ASSERT_GT(outward, 0.95) << "vertex " << v;
    }
    EXPECT_LT(worst, 0.05 * kH);
    RecordProperty("worst_radius_error_voxels", std::to_string(worst / kH));
}

TEST(Isosurface, BlurredBallEnclosesTheBallsVolumeAndArea) {
    const auto mesh = isosurface(blurred_ball_grid(1), float(blurred_ball(kRadius)));
    ASSERT_TRUE(is_closed(mesh));
    const auto volume = enclosed_volume(mesh);
    ASSERT_TRUE(volume);
    const double ball = 4.0 / 3.0 * std::numbers::pi * std::pow(kRadius, 3);
    // Flat triangles between vertices on the sphere cut inside it by about e²/(8R) for edges
    // e ≈ h: a relative volume deficit near 3h²/(8R²) ≈ 0.4 %.
    EXPECT_NEAR(*volume / ball, 1.0, 0.01);
    EXPECT_NEAR(surface_area(mesh) / (4 * std::numbers::pi * kRadius * kRadius), 1.0, 0.02);
}

TEST(Isosurface, AdaptivityMergesTrianglesAndStaysNearTheSphere) {
    // Merged cells take the mean of their crossings, which lies inside a convex surface: fewer
    // triangles for a vertex error that grows with the adaptivity but stays within a voxel.
    const auto g = blurred_ball_grid(1);
    const float level = float(blurred_ball(kRadius));
    const auto fine = isosurface(g, level, 0.0);
    for (const double adaptivity : {0.2, 0.5}) {
        const auto coarse = isosurface(g, level, adaptivity);
        EXPECT_LT(coarse.triangles.size(), fine.triangles.size());
        double worst = 0.0;
        for (const auto& p : coarse.vertices) {
            worst = std::max(worst, std::abs(distance_to_centre(p) - kRadius));
        }
        EXPECT_LT(worst, kH) << "adaptivity " << adaptivity;
        const std::string tag = "adaptivity_" + std::to_string(adaptivity);
        RecordProperty(tag + "_triangles", std::to_string(coarse.triangles.size()));
        RecordProperty(tag + "_worst_radius_error_voxels", std::to_string(worst / kH));
    }
}

TEST(Isosurface, VectorGridUsesItsMagnitude) {
    const float level = float(blurred_ball(kRadius));
    const auto scalar = isosurface(blurred_ball_grid(1), level);
    const auto vector = isosurface(blurred_ball_grid(3), level);
    ASSERT_EQ(vector.vertices.size(), scalar.vertices.size());
    ASSERT_EQ(vector.triangles.size(), scalar.triangles.size());
    for (std::size_t v = 0; v < scalar.vertices.size(); ++v) {
        for (int a = 0; a < 3; ++a) {
            ASSERT_NEAR(vector.vertices[v][a], scalar.vertices[v][a], 1e-4 * kH);
        }
    }
}

TEST(Isosurface, ConstantBoxMeetsTheBackgroundInAClosedSurface) {
    // Voxels 0..5 in each axis hold 1, nothing else is active: at level ½ every edge from an
    // active voxel centre to a background one is cut half-way. volumeToMesh is a dual method: one
    // vertex per cell, at the mean of the cell's crossings. Beyond the cube of the voxel centres
    // (side a = 5 voxels) a face cell's four crossings lie ½ out, an edge cell's mean ¼ out on two
    // axes, a corner cell's three crossings average to ⅙ out on all three: 6a² + 12a + 8 vertices.
    const auto g = testing::scalar_grid(
        "box", kH, {{grid::Coord{0, 0, 0}, {5, 5, 5}}},
        [](const WorldPoint& /*p*/) { return true; }, [](const WorldPoint& /*p*/) { return 1.0; });
    const auto mesh = isosurface(g, 0.5f);
    ASSERT_TRUE(is_closed(mesh));
    const double a = 5.0;
    ASSERT_EQ(mesh.vertices.size(), std::size_t(6 * a * a + 12 * a + 8));
    std::size_t face = 0;
    std::size_t edge = 0;
    std::size_t corner = 0;
    for (const auto& p : mesh.vertices) {
        std::array<double, 3> out{};  // how far beyond the centres' cube along each axis
        int beyond = 0;
        for (int axis = 0; axis < 3; ++axis) {
            out[axis] = std::max({0.0, -p[axis] / kH, p[axis] / kH - a});
            beyond += out[axis] > 0.0 ? 1 : 0;
        }
        const double expected = beyond == 1 ? 0.5 : beyond == 2 ? 0.25 : 1.0 / 6.0;
        for (const double o : out) {
            ASSERT_TRUE(o == 0.0 || std::abs(o - expected) < 1e-5) << o << " for " << beyond;
        }
        (beyond == 1 ? face : beyond == 2 ? edge : corner) += 1;
    }
    EXPECT_EQ(face, std::size_t(6 * a * a));
    EXPECT_EQ(edge, std::size_t(12 * a));
    EXPECT_EQ(corner, 8U);
    // Convex between the centres' cube grown by ⅙ and by ½ voxel.
    const auto volume = enclosed_volume(mesh);
    ASSERT_TRUE(volume);
    const double voxel = kH * kH * kH;
    EXPECT_GT(*volume, std::pow(a + 1.0 / 3.0, 3) * voxel);
    EXPECT_LT(*volume, std::pow(a + 1.0, 3) * voxel);
}

TEST(Isosurface, SphereOfCoarseGrainedParticlesHasItsRadius) {
    // Particles of radius a on a cubic lattice of spacing d = 2a fill the sites within 10 d of
    // the origin: solid fraction ν₀ = (4/3)πa³/d³ inside. Coarse-grained with W = d (the lattice's
    // ripple is e^{−2π²W²/d²}, nothing), ν is ν₀ times the blurred ball of the radius whose ball
    // holds the sites' volume N d³; its level there is that sphere.
    constexpr double a = 0.0005;
    constexpr double d = 2 * a;
    std::vector<float> position;
    std::vector<float> radius;
    std::vector<float> mass;
    const int n = 11;
    for (int i = -n; i <= n; ++i) {
        for (int j = -n; j <= n; ++j) {
            for (int k = -n; k <= n; ++k) {
                if (i * i + j * j + k * k <= 100) {
                    position.insert(position.end(), {float(i * d), float(j * d), float(k * d)});
                    radius.push_back(float(a));
                    mass.push_back(float(2500.0 * 4.0 / 3.0 * std::numbers::pi * a * a * a));
                }
            }
        }
    }
    const double sites = double(radius.size());
    const double sphere = std::cbrt(3.0 * sites * d * d * d / (4.0 * std::numbers::pi));
    CgParticles particles;
    particles.position = position;
    particles.radius = radius;
    particles.mass = mass;
    CoarseGrainSettings settings;
    settings.voxel_size = a;
    settings.kernel = {.width = d, .cutoff = 3.0};
    const auto grids = coarse_grain(particles, parse_fields("solid_fraction"), settings);
    ASSERT_EQ(grids.size(), 1U);
    const double nu0 = 4.0 / 3.0 * std::numbers::pi * a * a * a / (d * d * d);
    const testing::BlurredBall ball{{0.0, 0.0, 0.0}, sphere, d, a};
    const auto mesh = isosurface(grids[0], float(nu0 * ball.fraction(sphere)));
    ASSERT_GT(mesh.triangles.size(), 1000U);
    double worst = 0.0;
    for (const auto& p : mesh.vertices) {
        worst = std::max(worst, std::abs(std::hypot(p[0], p[1], p[2]) - sphere));
    }
    EXPECT_LT(worst, settings.voxel_size);
    RecordProperty("sphere_radius_voxels", std::to_string(sphere / a));
    RecordProperty("worst_radius_error_voxels", std::to_string(worst / a));
}

TEST(Isosurface, NothingAboveTheMaximum) {
    const auto mesh = isosurface(blurred_ball_grid(1), 1.5f);
    EXPECT_TRUE(mesh.vertices.empty());
    EXPECT_TRUE(mesh.triangles.empty());
    EXPECT_FALSE(enclosed_volume(mesh));
}

TEST(Isosurface, RefusesBadArguments) {
    const auto g = blurred_ball_grid(1);
    EXPECT_THROW((void)isosurface(g, std::nanf(""), 0.0), ValueError);
    EXPECT_THROW((void)isosurface(g, 0.5f, 1.5), ValueError);
}

}  // namespace
}  // namespace granary::continuum
