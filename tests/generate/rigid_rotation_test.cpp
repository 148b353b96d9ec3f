#include "tools/generate/rigid_rotation.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <unordered_map>

#include "core/error.h"
#include "tests/generate/kinematics_checks.h"
#include "tests/generate/written_run.h"
#include "tests/support/scratch.h"

namespace granary::generate {
namespace {

// The case's brief, written out here rather than taken from the model.
constexpr double kRadius = 0.1;
constexpr double kHeight = 0.05;
constexpr double kOmega = 2.0;
constexpr double kRadiusMin = 0.002;
constexpr double kRadiusMax = 0.003;

// Where the body point at p0 is after turning by ω t about +z.
glm::dvec3 turned(const glm::dvec3& p0, double t) {
    const double a = kOmega * t;
    return {p0.x * std::cos(a) - p0.y * std::sin(a), p0.x * std::sin(a) + p0.y * std::cos(a), p0.z};
}

glm::dvec3 rigid_velocity(const glm::dvec3& p) {
    return {-kOmega * p.y, kOmega * p.x, 0.0};
}

// Brute force over every pair: the deepest (r_i + r_j − d) / (r_i + r_j).
double deepest_overlap(const ParticleState& s) {
    double worst = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        for (std::size_t j = i + 1; j < s.size(); ++j) {
            const double reach = s.radius[i] + s.radius[j];
            const glm::dvec3 d = s.position[i] - s.position[j];
            if (glm::dot(d, d) < reach * reach) {
                worst = std::max(worst, (reach - glm::length(d)) / reach);
            }
        }
    }
    return worst;
}

class RigidRotationTest : public ::testing::Test {
  protected:
    static void SetUpTestSuite() { case_ = new RigidRotation(CaseParameters{}); }
    static void TearDownTestSuite() { delete case_; }
    static const RigidRotation& model() { return *case_; }

  private:
    static RigidRotation* case_;
};
RigidRotation* RigidRotationTest::case_ = nullptr;

TEST_F(RigidRotationTest, PackingIsDenseRandomPolydisperseAndInsideTheCylinder) {
    const auto s = model().particles(0.0);
    ASSERT_EQ(s.size(), 12'000u);
    double solid = 0.0;
    double sum = 0.0;
    double sum2 = 0.0;
    std::size_t inner = 0;
    std::size_t low = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const double r = s.radius[i];
        const glm::dvec3 p = s.position[i];
        ASSERT_EQ(s.id[i], static_cast<std::int32_t>(i + 1));
        ASSERT_GE(r, kRadiusMin);
        ASSERT_LE(r, kRadiusMax);
        ASSERT_EQ(s.material[i], r < 0.5 * (kRadiusMin + kRadiusMax) ? 1 : 2);
        ASSERT_LE(std::hypot(p.x, p.y), kRadius - r + 1e-12) << "id " << s.id[i];
        ASSERT_GE(p.z, r - 1e-12);
        ASSERT_LE(p.z, kHeight - r + 1e-12);
        solid += 4.0 / 3.0 * std::numbers::pi * r * r * r;
        sum += r;
        sum2 += r * r;
        inner += std::hypot(p.x, p.y) < kRadius / std::numbers::sqrt2 ? 1 : 0;
        low += p.z < 0.5 * kHeight ? 1 : 0;
    }
    const auto n = static_cast<double>(s.size());
    const double fill = solid / (std::numbers::pi * kRadius * kRadius * kHeight);
    EXPECT_GT(fill, 0.5);
    EXPECT_NEAR(fill, model().solid_fraction(), 1e-12);
    // Radii uniform in [2, 3] mm: mean 2.5 mm, standard deviation 1/√12 mm.
    EXPECT_NEAR(sum / n, 0.0025, 0.00002);
    EXPECT_NEAR(std::sqrt(sum2 / n - (sum / n) * (sum / n)), 0.001 / std::sqrt(12.0), 0.00002);
    // Filled evenly: half the area lies inside R/√2, half the height below H/2 (the walls'
    // excluded shells shift both shares by a few per cent).
    EXPECT_NEAR(static_cast<double>(inner) / n, 0.5, 0.05);
    EXPECT_NEAR(static_cast<double>(low) / n, 0.5, 0.03);
    const double overlap = deepest_overlap(s);
    EXPECT_LE(overlap, 1e-4);
    EXPECT_NEAR(overlap, model().max_relative_overlap(), 1e-9);
    RecordProperty("solid_fraction", fmt::format("{:.4f}", fill));
    RecordProperty("max_relative_overlap", fmt::format("{:.3g}", overlap));
}

TEST_F(RigidRotationTest, PositionsTurnExactlyAndVelocityIsOmegaCrossR) {
    const auto s0 = model().particles(0.0);
    for (const double t : {0.013, 0.7, 3.1, 40.0}) {
        const auto s = model().particles(t);
        ASSERT_EQ(s.size(), s0.size());
        for (std::size_t i = 0; i < s.size(); ++i) {
            ASSERT_EQ(s.id[i], s0.id[i]);
            ASSERT_LT(glm::length(s.position[i] - turned(s0.position[i], t)), 1e-14);
            ASSERT_LT(glm::length(s.velocity[i] - rigid_velocity(s.position[i])), 1e-14);
            ASSERT_EQ(s.angular_velocity[i], glm::dvec3(0.0, 0.0, kOmega));
            ASSERT_EQ(s.radius[i], s0.radius[i]);
        }
        // The rotation's central difference errs by ω³ r h² / 6 ≈ 1.3e-9 m/s at r = R.
        const auto errors = testing::central_difference_errors(model(), t, 1e-4);
        ASSERT_EQ(errors.size(), s.size());
        EXPECT_LT(*std::max_element(errors.begin(), errors.end()), 2e-9) << "t = " << t;
    }
    EXPECT_EQ(RigidRotation::velocity({0.05, 0.0, 0.01}), glm::dvec3(0.0, 0.1, 0.0));
    EXPECT_EQ(RigidRotation::angular_velocity(), glm::dvec3(0.0, 0.0, kOmega));
}

TEST(RigidRotation, WrittenRunHoldsTheRotationAndOmegaCrossR) {
    const RigidRotation model(CaseParameters{3000, 4});
    const auto steps = testing::write_and_read(model, granary::testing::scratch_path("run"), 5, {});
    ASSERT_EQ(steps.size(), 5u);
    const auto s0 = model.particles(0.0);
    for (std::size_t k = 0; k < steps.size(); ++k) {
        const auto& step = steps[k];
        EXPECT_NEAR(step.time, 0.01 * static_cast<double>(k), 1e-12);
        ASSERT_EQ(step.id.size(), s0.size());
        std::vector<std::int32_t> sorted = step.id;
        std::sort(sorted.begin(), sorted.end());
        std::vector<std::int32_t> expected(s0.size());
        std::iota(expected.begin(), expected.end(), 1);
        ASSERT_EQ(sorted, expected) << "step " << k;
        for (std::size_t i = 0; i < step.id.size(); ++i) {
            const auto row = static_cast<std::size_t>(step.id[i] - 1);
            const glm::dvec3 p = turned(s0.position[row], step.time);
            // float32 storage: half an ulp of the largest coordinate, 0.1 m.
            ASSERT_LT(glm::length(step.position[i] - p), 1.5e-8) << "id " << step.id[i];
            ASSERT_LT(glm::length(step.velocity[i] - rigid_velocity(p)), 3e-8);
            // What a coarse-graining sees: the file's velocity is ω × the file's position.
            ASSERT_LT(glm::length(step.velocity[i] - rigid_velocity(step.position[i])), 1e-7);
            ASSERT_EQ(step.angular_velocity[i], glm::dvec3(0.0, 0.0, kOmega));
            ASSERT_EQ(step.radius[i], static_cast<double>(static_cast<float>(s0.radius[row])));
            ASSERT_EQ(step.material[i], s0.material[row]);
        }
    }
}

TEST_F(RigidRotationTest, WallAndBaseTurnWithTheBody) {
    EXPECT_TRUE(model().surfaces_move());
    const auto at0 = model().surfaces(0.0);
    const auto later = model().surfaces(0.37);
    ASSERT_EQ(at0.size(), 2u);
    const Surface& wall = at0[0];
    const Surface& base = at0[1];
    EXPECT_EQ(wall.name, "wall");
    EXPECT_EQ(base.name, "base");
    for (const auto& p : wall.nodes) {
        ASSERT_NEAR(std::hypot(p.x, p.y), kRadius, 1e-15);
        ASSERT_GE(p.z, 0.0);
        ASSERT_LE(p.z, kHeight + 1e-15);
    }
    double base_area = 0.0;
    for (std::size_t e = 0; e < base.element_count(); ++e) {
        const std::int32_t* c = &base.connectivity[4 * e];
        const glm::dvec3 a = base.nodes[c[0]];
        const glm::dvec3 n1 = glm::cross(base.nodes[c[1]] - a, base.nodes[c[2]] - a);
        const glm::dvec3 n2 = glm::cross(base.nodes[c[2]] - a, base.nodes[c[3]] - a);
        ASSERT_LT(n1.z, 0.0) << "quad " << e << " faces into the cylinder";
        ASSERT_LT(n2.z, 0.0) << "quad " << e;
        base_area += 0.5 * (glm::length(n1) + glm::length(n2));
    }
    // The quads tile the regular 64-gon inscribed in the circle (its nodes evenly spaced):
    // area 32 R² sin(2π/64), 0.16 % short of πR².
    const double polygon = 32.0 * kRadius * kRadius * std::sin(2.0 * std::numbers::pi / 64.0);
    EXPECT_NEAR(base_area, polygon, 1e-12 * polygon);
    for (std::size_t e = 0; e < wall.element_count(); ++e) {
        const std::int32_t* c = &wall.connectivity[4 * e];
        const glm::dvec3 a = wall.nodes[c[0]];
        const glm::dvec3 normal = glm::cross(wall.nodes[c[1]] - a, wall.nodes[c[3]] - a);
        ASSERT_GT(glm::dot(normal, glm::dvec3(a.x, a.y, 0.0)), 0.0) << "quad " << e;
    }
    for (std::size_t s = 0; s < at0.size(); ++s) {
        ASSERT_EQ(later[s].connectivity, at0[s].connectivity);
        for (std::size_t i = 0; i < at0[s].nodes.size(); ++i) {
            ASSERT_LT(glm::length(later[s].nodes[i] - turned(at0[s].nodes[i], 0.37)), 1e-15);
        }
    }
}

TEST(RigidRotation, IsDeterministicAndRejectsBadCounts) {
    const auto a = RigidRotation(CaseParameters{500, 9}).particles(0.2);
    const auto b = RigidRotation(CaseParameters{500, 9}).particles(0.2);
    const auto c = RigidRotation(CaseParameters{500, 10}).particles(0.2);
    EXPECT_EQ(a.position, b.position);
    EXPECT_EQ(a.radius, b.radius);
    EXPECT_NE(a.position, c.position);
    EXPECT_LE(RigidRotation(CaseParameters{500, 9}).description().size(), 79u);
    for (const std::int64_t n : {std::int64_t{-1}, std::int64_t{14'000}}) {
        try {
            const RigidRotation r(CaseParameters{n, 1});
            FAIL() << n << " particles were accepted";
        } catch (const ValueError& e) {
            EXPECT_NE(std::string(e.what()).find("do not fit"), std::string::npos) << e.what();
        }
    }
}

}  // namespace
}  // namespace granary::generate
