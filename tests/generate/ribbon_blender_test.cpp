#include "tools/generate/ribbon_blender.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "tests/generate/kinematics_checks.h"

namespace granary::generate {
namespace {

class RibbonBlenderTest : public ::testing::Test {
  protected:
    static void SetUpTestSuite() { blender_ = new RibbonBlender(CaseParameters{}); }
    static void TearDownTestSuite() { delete blender_; }
    static const RibbonBlender& blender() { return *blender_; }

  private:
    static RibbonBlender* blender_;
};
RibbonBlender* RibbonBlenderTest::blender_ = nullptr;

TEST_F(RibbonBlenderTest, HasOneHundredThousandSpheresOfSixMillimetresWithIdsOneToN) {
    const auto s = blender().particles(0.0);
    ASSERT_EQ(s.size(), 100'000u);
    for (std::size_t i = 0; i < s.size(); ++i) {
        ASSERT_EQ(s.id[i], static_cast<std::int32_t>(i + 1));
        ASSERT_DOUBLE_EQ(s.radius[i], 0.003);
    }
}

TEST_F(RibbonBlenderTest, FillsTheLowerPartOfTheTroughBelowAFreeSurface) {
    const auto s = blender().particles(0.0);
    const double surface = blender().free_surface();
    // 100,000 spheres at 1.1-diameter FCC spacing fill the round bottom and a little more.
    EXPECT_GT(surface, 0.0);
    EXPECT_LT(surface, 0.5 * blender().geometry().wall_height);
    double lowest = 1.0;
    for (const auto& p : s.position) {
        ASSERT_LE(p.z, surface + 1e-12);
        lowest = std::min(lowest, p.z);
    }
    EXPECT_LT(lowest, -0.14);  // the bed reaches the bottom of the trough
}

TEST_F(RibbonBlenderTest, ParticlesStayInsideTheTrough) {
    for (const double t : {0.0, 0.37, 1.0, 2.0, 4.0, 6.5, 100.0}) {
        const auto s = blender().particles(t);
        for (std::size_t i = 0; i < s.size(); ++i) {
            ASSERT_TRUE(blender().inside_trough(s.position[i]))
                << "particle " << s.id[i] << " at t = " << t << " is at (" << s.position[i].x
                << ", " << s.position[i].y << ", " << s.position[i].z << ")";
        }
    }
}

TEST_F(RibbonBlenderTest, NoTwoSpheresOverlapAtAnyTime) {
    for (const double t : {0.0, 1.3, 5.0}) {
        const auto summary = testing::overlaps(blender().particles(t));
        EXPECT_EQ(summary.overlapping_pairs, 0u) << "t = " << t;
    }
}

TEST_F(RibbonBlenderTest, VelocityIsTheTimeDerivativeOfPositionToSecondOrder) {
    for (const double t : {0.2, 1.0, 3.3}) {
        const double h = 1e-2;
        const auto coarse = testing::central_difference_errors(blender(), t, h);
        const auto fine = testing::central_difference_errors(blender(), t, h / 2);
        ASSERT_EQ(coarse.size(), 100'000u);
        const double e1 = *std::max_element(coarse.begin(), coarse.end());
        const double e2 = *std::max_element(fine.begin(), fine.end());
        // Central differences err by v'''·h²/6: about 1e-6 m/s here, and a quarter at h/2.
        EXPECT_LT(e1, 1e-5);
        EXPECT_GT(e1, 0.0);
        EXPECT_NEAR(e1 / e2, 4.0, 0.2) << "t = " << t;
    }
}

TEST_F(RibbonBlenderTest, CoreRotatesAndTheTwoRegionsDriftAxiallyInOppositeDirections) {
    const auto s0 = blender().particles(0.0);
    const double t = 1.0;
    const auto s1 = blender().particles(t);
    const auto& g = blender().geometry();
    const double drift = g.axial_amplitude * std::sin(2.0 * std::numbers::pi * t / g.axial_period);
    std::size_t core = 0;
    std::size_t shell = 0;
    for (std::size_t i = 0; i < s0.size(); ++i) {
        const double dx = s1.position[i].x - s0.position[i].x;
        const glm::dvec3 c{0.0, 0.0, blender().core_centre_z()};
        const glm::dvec3 a = s0.position[i] - c;
        const glm::dvec3 b = s1.position[i] - c;
        if (s0.angular_velocity[i].x != 0.0) {
            ++core;
            EXPECT_NEAR(dx, -drift, 1e-12);
            // Rotated by core_spin · t about the core axis, radius kept.
            const double turned = std::atan2(a.y * b.z - a.z * b.y, a.y * b.y + a.z * b.z);
            if (std::hypot(a.y, a.z) > 1e-6) {  // a sphere on the axis has no angle
                ASSERT_NEAR(turned, g.core_spin * t, 1e-9);
            }
            ASSERT_NEAR(std::hypot(a.y, a.z), std::hypot(b.y, b.z), 1e-12);
        } else {
            ++shell;
            EXPECT_NEAR(dx, drift, 1e-12);
            EXPECT_EQ(s1.position[i].y, s0.position[i].y);
        }
    }
    // Both regions hold a real share of the bed.
    EXPECT_GT(core, 30'000u);
    EXPECT_GT(shell, 30'000u);
}

TEST_F(RibbonBlenderTest, RibbonsTurnAtThirtyRpmAndTheTroughStaysPut) {
    const auto a = blender().surfaces(0.0);
    const double t = 0.25;
    const auto b = blender().surfaces(t);
    ASSERT_EQ(a.size(), 4u);
    EXPECT_EQ(a[0].name, "trough");
    EXPECT_EQ(a[0].type, ensight::ElementType::quad4);
    EXPECT_EQ(a[1].type, ensight::ElementType::tria3);
    EXPECT_EQ(a[2].type, ensight::ElementType::tria3);
    for (std::size_t n = 0; n < a[0].nodes.size(); ++n) {
        ASSERT_EQ(a[0].nodes[n], b[0].nodes[n]);
    }
    const double turned = std::numbers::pi * t;  // 30 rpm = π rad/s
    for (const std::size_t part : {1u, 2u, 3u}) {
        ASSERT_EQ(a[part].connectivity, b[part].connectivity);
        for (std::size_t n = 0; n < a[part].nodes.size(); ++n) {
            const auto& p = a[part].nodes[n];
            const auto& q = b[part].nodes[n];
            const double angle = std::atan2(p.y * q.z - p.z * q.y, p.y * q.y + p.z * q.z);
            ASSERT_NEAR(angle, turned, 1e-9);
            ASSERT_EQ(p.x, q.x);
        }
    }
    // Opposite pitch: along x the outer ribbon turns one way, the inner one the other.
    auto winding = [](const Surface& s) {
        const auto& p = s.nodes[0];
        const auto& q = s.nodes[10];
        return std::atan2(p.y * q.z - p.z * q.y, p.y * q.y + p.z * q.z);
    };
    EXPECT_GT(winding(a[1]), 0.0);
    EXPECT_LT(winding(a[2]), 0.0);
    // Ribbons are 30 mm wide.
    double inner = 1.0;
    double outer = 0.0;
    for (const auto& p : a[1].nodes) {
        inner = std::min(inner, std::hypot(p.y, p.z));
        outer = std::max(outer, std::hypot(p.y, p.z));
    }
    EXPECT_NEAR(outer - inner, 0.03, 1e-9);
}

TEST(RibbonBlender, IsDeterministicAndChecksItsParameters) {
    const RibbonBlender a(CaseParameters{2000, 7});
    const RibbonBlender b(CaseParameters{2000, 7});
    const auto sa = a.particles(0.8);
    const auto sb = b.particles(0.8);
    ASSERT_EQ(sa.size(), 2000u);
    EXPECT_EQ(sa.position, sb.position);
    EXPECT_THROW(RibbonBlender(CaseParameters{-5, 1}), ValueError);
    EXPECT_THROW(RibbonBlender(CaseParameters{5'000'000, 1}), ValueError);
}

}  // namespace
}  // namespace granary::generate
