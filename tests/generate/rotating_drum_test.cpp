#include "tools/generate/rotating_drum.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "core/error.h"
#include "tests/generate/kinematics_checks.h"
#include "tools/generate/run_writer.h"

namespace granary::generate {
namespace {

constexpr double kDensity = 2500.0;

// One drum for the tests that only read it: the warm-up is the costly part.
const RotatingDrum& drum() {
    static const RotatingDrum d(CaseParameters{800, 1});
    return d;
}

// The drum's own velocity at p: Ω × p about +y.
glm::dvec3 wall_velocity(const RotatingDrum& d, const glm::dvec3& p) {
    const double w = d.angular_velocity();
    return {w * p.z, 0.0, -w * p.x};
}

// Particles moving against the drum by more than half the wall speed: the flowing layer.
std::vector<std::size_t> flowing(const RotatingDrum& d, const ParticleState& s) {
    const double wall = d.angular_velocity() * d.drum_radius();
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (glm::length(s.velocity[i] - wall_velocity(d, s.position[i])) > 0.5 * wall) {
            out.push_back(i);
        }
    }
    return out;
}

TEST(RotatingDrum, HasTheRequestedSpheresWithAscendingIds) {
    const auto& d = drum();
    const auto s = d.particles(0.0);
    ASSERT_EQ(s.size(), 800u);
    std::array<int, 4> per_size{};
    for (std::size_t i = 0; i < s.size(); ++i) {
        ASSERT_EQ(s.id[i], static_cast<std::int32_t>(i + 1));
        const double r = s.radius[i];
        const int k = r < 0.00115 ? 0 : r < 0.0015 ? 1 : r < 0.00185 ? 2 : 3;
        ++per_size[static_cast<std::size_t>(k)];
        EXPECT_EQ(s.material[i], k < 2 ? 1 : 2);
    }
    EXPECT_EQ(per_size, (std::array<int, 4>{240, 240, 200, 120}));
    EXPECT_LE(d.description().size(), 79u);
    EXPECT_THROW((void)d.particles(-0.01), ValueError);
    EXPECT_THROW(RotatingDrum(CaseParameters{50, 1}), ValueError);
    // The DEM step resolves the shortest contact in about 15 steps.
    EXPECT_NEAR(d.contact_duration() / d.dem_step(), 15.0, 1e-9);
    EXPECT_GE(d.warm_up_time(), 0.3);
    RecordProperty("warm_up_s", fmt::format("{:.2f}", d.warm_up_time()));
}

TEST(RotatingDrum, VelocityIsConsistentWithPositionsOverAFewSteps) {
    const auto& d = drum();
    const double h = 3.0 * d.dem_step();
    const double t = 0.05;
    const auto a = d.particles(t);
    const auto b = d.particles(t + h);
    // x(t+h) − x(t) − v(t)h = ∫(v − v(t)), which is at most h · max |v(s) − v(t)|; the change
    // over the whole interval stands in for that maximum, with room for a turn within it.
    double worst_ratio = 0.0;
    std::size_t within = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const double error = glm::length(b.position[i] - a.position[i] - h * a.velocity[i]);
        const double change = glm::length(b.velocity[i] - a.velocity[i]);
        within += error <= h * change + 1e-12 ? 1 : 0;
        worst_ratio = std::max(worst_ratio, error / (h * glm::length(a.velocity[i]) + 1e-12));
        ASSERT_LT(error, 4.0 * h * change + 1e-10) << "id " << a.id[i];
    }
    EXPECT_GE(static_cast<double>(within), 0.97 * static_cast<double>(a.size()));
    RecordProperty("worst_error_over_displacement", fmt::format("{:.3g}", worst_ratio));
}

TEST(RotatingDrum, FlowingSpheresChangeSpeedWithinOneFrame) {
    const auto& d = drum();
    const double t = 0.1;
    const auto a = d.particles(t);
    const auto moving = flowing(d, a);
    ASSERT_GT(moving.size(), a.size() / 10);
    for (const double dt : {0.01, 0.02, 0.04}) {
        const auto b = d.particles(t + dt);
        std::size_t speed_jumps = 0;
        std::size_t velocity_jumps = 0;
        for (const auto i : moving) {
            const double v0 = glm::length(a.velocity[i]);
            speed_jumps += std::abs(glm::length(b.velocity[i]) - v0) >= 0.5 * v0 ? 1 : 0;
            velocity_jumps += glm::length(b.velocity[i] - a.velocity[i]) >= 0.5 * v0 ? 1 : 0;
        }
        double farthest = 0.0;
        for (std::size_t i = 0; i < a.size(); ++i) {
            farthest = std::max(farthest, glm::length(b.position[i] - a.position[i]) / a.radius[i]);
        }
        const double n = static_cast<double>(moving.size());
        const double speed_share = static_cast<double>(speed_jumps) / n;
        const double velocity_share = static_cast<double>(velocity_jumps) / n;
        std::printf(
            "dt %.2f s: %zu flowing; speed changed >= 50 %%: %.1f %%, velocity changed "
            ">= 50 %% of the speed: %.1f %%; farthest move %.1f radii\n",
            dt, moving.size(), 100.0 * speed_share, 100.0 * velocity_share, farthest);
        RecordProperty(fmt::format("speed_share_dt{:.2f}", dt), fmt::format("{:.3f}", speed_share));
        RecordProperty(fmt::format("velocity_share_dt{:.2f}", dt),
                       fmt::format("{:.3f}", velocity_share));
        RecordProperty(fmt::format("farthest_radii_dt{:.2f}", dt), fmt::format("{:.1f}", farthest));
        EXPECT_GE(speed_share, 0.12) << "dt " << dt;
        EXPECT_GE(velocity_share, 0.4) << "dt " << dt;
        if (dt >= 0.02) {
            EXPECT_GE(farthest, 3.0) << "dt " << dt;
        }
    }
}

TEST(RotatingDrum, StaysInsideWithSmallOverlapsAndBoundedEnergy) {
    const auto& d = drum();
    const double wall = d.angular_velocity() * d.drum_radius();
    double worst_pair = 0.0;
    double worst_wall = 0.0;
    for (double t = 0.0; t <= 0.2001; t += 0.025) {
        const auto s = d.particles(t);
        double energy = 0.0;
        double mass = 0.0;
        for (std::size_t i = 0; i < s.size(); ++i) {
            const glm::dvec3 p = s.position[i];
            const double r = s.radius[i];
            const double out = std::max(
                {std::hypot(p.x, p.z) + r - d.drum_radius(), r - p.y, p.y + r - d.drum_length()});
            worst_wall = std::max(worst_wall, out / r);
            const double m = kDensity * 4.0 / 3.0 * std::numbers::pi * r * r * r;
            energy += 0.5 * m * glm::dot(s.velocity[i], s.velocity[i]);
            mass += m;
        }
        // The flowing layer moves at a few wall speeds; a blow-up would be far above this.
        EXPECT_LT(energy / mass, 0.5 * (2.0 * wall) * (2.0 * wall)) << "t = " << t;
        EXPECT_GT(energy / mass, 0.5 * 0.1 * wall * wall) << "t = " << t;
        // Every pair (n² is cheap at this size), against the smaller radius.
        for (std::size_t i = 0; i < s.size(); ++i) {
            for (std::size_t j = i + 1; j < s.size(); ++j) {
                const double gap =
                    glm::length(s.position[i] - s.position[j]) - s.radius[i] - s.radius[j];
                worst_pair = std::max(worst_pair, -gap / std::min(s.radius[i], s.radius[j]));
            }
        }
    }
    EXPECT_LT(worst_pair, 0.05);
    EXPECT_LT(worst_wall, 0.05);
    RecordProperty("worst_wall_overlap_over_radius", fmt::format("{:.4f}", worst_wall));
    RecordProperty("worst_pair_overlap_over_smaller_radius", fmt::format("{:.4f}", worst_pair));
    std::printf(
        "worst overlap: %.2f %% of the smaller radius between spheres, %.2f %% of the "
        "radius at the walls\n",
        100.0 * worst_pair, 100.0 * worst_wall);
}

TEST(RotatingDrum, APassiveRegionTurnsWithTheDrumUnderAFlowingLayer) {
    const auto& d = drum();
    const double R = d.drum_radius();
    const double wall = d.angular_velocity() * R;
    const auto s = d.particles(0.0);
    // Frame 0 already shows the steady bed: lifted towards −x (the side the bottom turns to).
    EXPECT_GT(d.bed_angle(), 20.0 * std::numbers::pi / 180.0);
    EXPECT_LT(d.bed_angle(), 50.0 * std::numbers::pi / 180.0);
    // Near the wall at the bottom the bed moves with the wall.
    double along = 0.0;
    std::size_t bottom = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const glm::dvec3 p = s.position[i];
        if (std::hypot(p.x, p.z) > R - 2.5 * 0.002 && p.z < -0.8 * R) {
            const glm::dvec3 w = wall_velocity(d, p);
            along += glm::dot(s.velocity[i], w) / glm::dot(w, w);
            ++bottom;
        }
    }
    ASSERT_GT(bottom, 10u);
    along /= static_cast<double>(bottom);
    EXPECT_GT(along, 0.8);
    EXPECT_LT(along, 1.1);
    // "Up" out of the bed: from its centre of mass towards the axis.
    const glm::dvec3 up{std::sin(d.bed_angle()), 0.0, std::cos(d.bed_angle())};
    std::vector<double> height;
    std::vector<std::pair<double, std::size_t>> by_speed;
    for (std::size_t i = 0; i < s.size(); ++i) {
        height.push_back(glm::dot(s.position[i], up));
        by_speed.emplace_back(glm::length(s.velocity[i]), i);
    }
    const double surface = testing::quantile(height, 0.99);
    const double floor = testing::quantile(height, 0.01);
    std::sort(by_speed.rbegin(), by_speed.rend());
    const std::size_t fastest = s.size() / 50;
    double depth = 0.0;
    double speed = 0.0;
    for (std::size_t k = 0; k < fastest; ++k) {
        depth += (surface - height[by_speed[k].second]) / (surface - floor);
        speed += by_speed[k].first;
    }
    depth /= static_cast<double>(fastest);
    speed /= static_cast<double>(fastest);
    std::printf(
        "bed angle %.1f°, bottom layer at %.2f of the wall speed, fastest 2 %% at %.2f "
        "wall speeds, %.2f of the bed depth below the surface\n",
        d.bed_angle() * 180.0 / std::numbers::pi, along, speed / wall, depth);
    EXPECT_GT(speed, 1.5 * wall);
    EXPECT_LT(depth, 0.25);
    RecordProperty("fastest_speed_over_wall", fmt::format("{:.2f}", speed / wall));
    RecordProperty("fastest_depth_share", fmt::format("{:.3f}", depth));
}

TEST(RotatingDrum, IsDeterministicAndRandomAccess) {
    const RotatingDrum a(CaseParameters{300, 7});
    const RotatingDrum b(CaseParameters{300, 7});
    const RotatingDrum c(CaseParameters{300, 8});
    const auto later = a.particles(0.03);
    const auto early = a.particles(0.0123);  // earlier: restarts from the warm-up state
    const auto direct = b.particles(0.0123);
    EXPECT_EQ(early.position, direct.position);
    EXPECT_EQ(early.velocity, direct.velocity);
    EXPECT_EQ(early.angular_velocity, direct.angular_velocity);
    EXPECT_EQ(a.particles(0.03).position, later.position);
    EXPECT_EQ(b.particles(0.03).velocity, later.velocity);
    EXPECT_NE(c.particles(0.03).position, later.position);
    EXPECT_EQ(a.warm_up_time(), b.warm_up_time());
}

TEST(RotatingDrum, SurfacesTurnWithTheDrum) {
    const auto& d = drum();
    EXPECT_TRUE(d.surfaces_move());
    const auto s0 = d.surfaces(0.0);
    const double t = 0.1;
    const auto s1 = d.surfaces(t);
    ASSERT_EQ(s0.size(), 2u);
    EXPECT_EQ(s0[0].type, ensight::ElementType::quad4);
    EXPECT_EQ(s0[1].type, ensight::ElementType::tria3);
    const double a = d.angular_velocity() * t;
    for (std::size_t k = 0; k < s0[0].nodes.size(); ++k) {
        const glm::dvec3 p = s0[0].nodes[k];
        const glm::dvec3 q = s1[0].nodes[k];
        ASSERT_NEAR(std::hypot(p.x, p.z), d.drum_radius(), 1e-12);
        ASSERT_NEAR(q.x, std::cos(a) * p.x + std::sin(a) * p.z, 1e-12);
        ASSERT_NEAR(q.z, -std::sin(a) * p.x + std::cos(a) * p.z, 1e-12);
    }
    // Quads face out of the drum, and the end discs face out along ∓y.
    for (const auto& surface : s0) {
        for (std::size_t e = 0; e < surface.element_count(); ++e) {
            const std::int32_t* c =
                &surface.connectivity[surface.type == ensight::ElementType::quad4 ? 4 * e : 3 * e];
            const glm::dvec3 p0 = surface.nodes[static_cast<std::size_t>(c[0])];
            const glm::dvec3 p1 = surface.nodes[static_cast<std::size_t>(c[1])];
            const glm::dvec3 p2 = surface.nodes[static_cast<std::size_t>(c[2])];
            const glm::dvec3 normal = glm::cross(p1 - p0, p2 - p0);
            const glm::dvec3 centre = (p0 + p1 + p2) / 3.0;
            const glm::dvec3 outward = surface.type == ensight::ElementType::quad4
                                           ? glm::dvec3{centre.x, 0.0, centre.z}
                                           : glm::dvec3{0.0, centre.y - 0.5 * d.drum_length(), 0.0};
            ASSERT_GT(glm::dot(normal, outward), 0.0) << surface.name << " element " << e;
        }
    }
}

TEST(RotatingDrum, TheRunWriterWritesIt) {
    const auto& d = drum();
    const auto dir = std::filesystem::temp_directory_path() / "granary-rotating-drum";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    RunOptions o;
    o.steps = 3;
    o.dt = 0.02;
    o.progress = false;
    const auto summary = write_run(d, dir, o);
    EXPECT_EQ(summary.times, (std::vector<double>{0.0, 0.02, 0.04}));
    EXPECT_EQ(summary.particle_counts, std::vector<std::size_t>(3, 800));
    ASSERT_EQ(summary.parts.size(), 2u);
    EXPECT_TRUE(summary.parts[0].moving);
    EXPECT_TRUE(std::filesystem::exists(dir / "rotating-drum.case"));
    EXPECT_TRUE(std::filesystem::exists(dir / "rotating-drum.00002.geo"));
    EXPECT_TRUE(std::filesystem::exists(dir / "rotating-drum.00002.velocity"));
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace granary::generate
