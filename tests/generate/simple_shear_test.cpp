#include "tools/generate/simple_shear.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "core/error.h"
#include "tests/generate/written_run.h"
#include "tests/support/scratch.h"

namespace granary::generate {
namespace {

// The case's brief, written out here rather than taken from the model.
constexpr double kLength = 0.1;
constexpr double kWidth = 0.05;
constexpr double kHeight = 0.1;
constexpr double kShearRate = 5.0;
constexpr double kRestHeight = 0.05;

double shear_speed(double z) {
    return kShearRate * (z - kRestHeight);
}

// x advected by the profile for t, wrapped into [0, L).
double advected_x(const glm::dvec3& p0, double t) {
    const double x = p0.x + shear_speed(p0.z) * t;
    return x - kLength * std::floor(x / kLength);
}

// The x distance between a and b through the nearest periodic image.
double periodic_dx(double a, double b) {
    const double d = a - b;
    return d - kLength * std::round(d / kLength);
}

// Brute force over every pair, nearest images in x: the deepest (r_i + r_j − d) / (r_i + r_j).
double deepest_overlap(const ParticleState& s) {
    double worst = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        for (std::size_t j = i + 1; j < s.size(); ++j) {
            const double reach = s.radius[i] + s.radius[j];
            const glm::dvec3 d{periodic_dx(s.position[i].x, s.position[j].x),
                               s.position[i].y - s.position[j].y,
                               s.position[i].z - s.position[j].z};
            if (glm::dot(d, d) < reach * reach) {
                worst = std::max(worst, (reach - glm::length(d)) / reach);
            }
        }
    }
    return worst;
}

TEST(SimpleShear, PackingIsDenseRandomAndInsideTheBox) {
    const SimpleShear model(CaseParameters{});
    const auto s = model.particles(0.0);
    ASSERT_EQ(s.size(), 3'900u);
    double solid = 0.0;
    std::size_t low = 0;
    std::size_t left = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const double r = s.radius[i];
        const glm::dvec3 p = s.position[i];
        ASSERT_EQ(s.id[i], static_cast<std::int32_t>(i + 1));
        ASSERT_GE(r, 0.002);
        ASSERT_LE(r, 0.003);
        ASSERT_GE(p.x, 0.0);
        ASSERT_LT(p.x, kLength);
        ASSERT_GE(p.y, r - 1e-12);
        ASSERT_LE(p.y, kWidth - r + 1e-12);
        ASSERT_GE(p.z, r - 1e-12);
        ASSERT_LE(p.z, kHeight - r + 1e-12);
        solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
        low += p.z < kRestHeight ? 1 : 0;
        left += p.x < 0.5 * kLength ? 1 : 0;
    }
    const auto n = static_cast<double>(s.size());
    const double fill = solid / (kLength * kWidth * kHeight);
    EXPECT_GT(fill, 0.5);
    EXPECT_NEAR(fill, model.solid_fraction(), 1e-12);
    // Periodic in x, so no wall layers there: the halves hold the same share.
    EXPECT_NEAR(static_cast<double>(left) / n, 0.5, 0.03);
    EXPECT_NEAR(static_cast<double>(low) / n, 0.5, 0.03);
    const double overlap = deepest_overlap(s);
    EXPECT_LE(overlap, 1e-4);
    EXPECT_NEAR(overlap, model.max_relative_overlap(), 1e-9);
    RecordProperty("solid_fraction", fmt::format("{:.4f}", fill));
    RecordProperty("max_relative_overlap", fmt::format("{:.3g}", overlap));
}

TEST(SimpleShear, PositionsAdvectWithTheLinearProfile) {
    const SimpleShear model(CaseParameters{1500, 2});
    const auto s0 = model.particles(0.0);
    std::size_t wrapped = 0;
    for (const double t : {0.01, 0.37, 2.0, 55.5}) {
        const auto s = model.particles(t);
        ASSERT_EQ(s.size(), s0.size());
        for (std::size_t i = 0; i < s.size(); ++i) {
            const glm::dvec3 p0 = s0.position[i];
            ASSERT_EQ(s.id[i], s0.id[i]);
            ASSERT_LT(std::abs(periodic_dx(s.position[i].x, advected_x(p0, t))), 1e-12 * (1.0 + t));
            ASSERT_EQ(s.position[i].y, p0.y);
            ASSERT_EQ(s.position[i].z, p0.z);
            ASSERT_GE(s.position[i].x, 0.0);
            ASSERT_LT(s.position[i].x, kLength);
            ASSERT_EQ(s.velocity[i], glm::dvec3(shear_speed(p0.z), 0.0, 0.0));
            ASSERT_EQ(s.angular_velocity[i], glm::dvec3(0.0, 0.5 * kShearRate, 0.0));
            wrapped += std::abs(p0.x + shear_speed(p0.z) * t - s.position[i].x) > 1e-9 ? 1 : 0;
        }
    }
    EXPECT_GT(wrapped, 1000u);  // the periodic wrap is exercised, not just straight motion
    // A central difference through the wrap, taken on the nearest image, is exact.
    const double h = 0.05;
    const auto before = model.particles(1.0 - h);
    const auto after = model.particles(1.0 + h);
    const auto now = model.particles(1.0);
    for (std::size_t i = 0; i < now.size(); ++i) {
        const double vx = periodic_dx(after.position[i].x, before.position[i].x) / (2.0 * h);
        ASSERT_NEAR(vx, now.velocity[i].x, 1e-9) << "id " << now.id[i];
    }
}

TEST(SimpleShear, WrittenRunHoldsTheLinearProfile) {
    const SimpleShear model(CaseParameters{2000, 5});
    const auto steps = testing::write_and_read(model, granary::testing::scratch_path("run"), 6, {});
    ASSERT_EQ(steps.size(), 6u);
    const auto s0 = model.particles(0.0);
    for (std::size_t k = 0; k < steps.size(); ++k) {
        const auto& step = steps[k];
        EXPECT_NEAR(step.time, 0.01 * static_cast<double>(k), 1e-12);
        std::vector<std::int32_t> sorted = step.id;
        std::sort(sorted.begin(), sorted.end());
        std::vector<std::int32_t> expected(s0.size());
        std::iota(expected.begin(), expected.end(), 1);
        ASSERT_EQ(sorted, expected) << "step " << k;
        for (std::size_t i = 0; i < step.id.size(); ++i) {
            const auto row = static_cast<std::size_t>(step.id[i] - 1);
            const glm::dvec3 p0 = s0.position[row];
            // float32 storage: half an ulp of 0.1 m (a sphere at the wrap may sit on either side).
            const double dx = periodic_dx(step.position[i].x, advected_x(p0, step.time));
            ASSERT_LT(std::abs(dx), 1e-8) << "id " << step.id[i];
            ASSERT_NEAR(step.position[i].y, p0.y, 4e-9);
            ASSERT_NEAR(step.position[i].z, p0.z, 4e-9);
            // What a coarse-graining sees: v_x = γ̇ (z − z₀) of the file's own z.
            ASSERT_NEAR(step.velocity[i].x, shear_speed(step.position[i].z), 1e-7);
            ASSERT_EQ(step.velocity[i].y, 0.0);
            ASSERT_EQ(step.velocity[i].z, 0.0);
            ASSERT_EQ(step.angular_velocity[i], glm::dvec3(0.0, 0.5 * kShearRate, 0.0));
            ASSERT_EQ(step.radius[i], static_cast<double>(static_cast<float>(s0.radius[row])));
        }
    }
}

TEST(SimpleShear, PlatesBoundTheBoxAndFaceOut) {
    const SimpleShear model(CaseParameters{200, 1});
    EXPECT_FALSE(model.surfaces_move());
    const auto plates = model.surfaces(0.0);
    ASSERT_EQ(plates.size(), 2u);
    for (const Surface& plate : plates) {
        const double z = plate.name == "bottom" ? 0.0 : kHeight;
        const double outward = plate.name == "bottom" ? -1.0 : 1.0;
        double area = 0.0;
        for (std::size_t e = 0; e < plate.element_count(); ++e) {
            const std::int32_t* c = &plate.connectivity[4 * e];
            const glm::dvec3 a = plate.nodes[c[0]];
            const glm::dvec3 normal = glm::cross(plate.nodes[c[1]] - a, plate.nodes[c[3]] - a);
            ASSERT_GT(normal.z * outward, 0.0) << plate.name << " quad " << e;
            area += glm::length(normal);
        }
        for (const auto& p : plate.nodes) {
            ASSERT_EQ(p.z, z);
        }
        EXPECT_NEAR(area, kLength * kWidth, 1e-15) << plate.name;
    }
}

TEST(SimpleShear, IsDeterministicAndRejectsBadCounts) {
    const auto a = SimpleShear(CaseParameters{400, 3}).particles(0.5);
    const auto b = SimpleShear(CaseParameters{400, 3}).particles(0.5);
    const auto c = SimpleShear(CaseParameters{400, 4}).particles(0.5);
    EXPECT_EQ(a.position, b.position);
    EXPECT_NE(a.position, c.position);
    EXPECT_LE(SimpleShear(CaseParameters{400, 3}).description().size(), 79u);
    EXPECT_THROW(SimpleShear(CaseParameters{-3, 1}), ValueError);
    EXPECT_THROW(SimpleShear(CaseParameters{5000, 1}), ValueError);
}

}  // namespace
}  // namespace granary::generate
