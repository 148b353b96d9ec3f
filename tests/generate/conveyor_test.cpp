#include "tools/generate/conveyor.h"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/error.h"
#include "tests/generate/kinematics_checks.h"

namespace granary::generate {
namespace {

// The specification's numbers, written out here so the tests do not read them from the model.
constexpr double kBeltSpeed = 2.5;
constexpr double kBeltWidth = 0.45;
constexpr double kDiameterMin = 0.015;
constexpr double kDiameterMax = 0.030;

class ConveyorTest : public ::testing::Test {
  protected:
    static void SetUpTestSuite() { conveyor_ = new Conveyor(CaseParameters{}); }
    static void TearDownTestSuite() { delete conveyor_; }
    static const Conveyor& conveyor() { return *conveyor_; }

  private:
    static Conveyor* conveyor_;
};
Conveyor* ConveyorTest::conveyor_ = nullptr;

std::set<std::int32_t> ids(const ParticleState& s) {
    return {s.id.begin(), s.id.end()};
}

std::size_t count_not_in(const std::set<std::int32_t>& a, const std::set<std::int32_t>& b) {
    return static_cast<std::size_t>(
        std::count_if(a.begin(), a.end(), [&](std::int32_t id) { return b.find(id) == b.end(); }));
}

TEST_F(ConveyorTest, CountChangesExactlyByBirthsLessDeathsAndTheIdsSayWhich) {
    const Conveyor& c = conveyor();
    // Intervals shorter than the shortest residence (about 8 s), so no particle is both born
    // and gone within one; one of them is a single step, one starts at t = 0.
    const std::vector<std::pair<double, double>> intervals{
        {0.0, 0.37}, {1.0, 1.01}, {2.5, 3.1}, {4.4, 4.4 + 0.0132}, {6.0, 9.5}, {20.0, 27.0}};
    for (const auto& [t0, t1] : intervals) {
        const auto s0 = c.particles(t0);
        const auto s1 = c.particles(t1);
        const std::int64_t born = c.born_between(t0, t1);
        const std::int64_t died = c.died_between(t0, t1);
        EXPECT_EQ(static_cast<std::int64_t>(s1.size()) - static_cast<std::int64_t>(s0.size()),
                  born - died)
            << "(" << t0 << ", " << t1 << "]";
        const auto ids0 = ids(s0);
        const auto ids1 = ids(s1);
        EXPECT_EQ(count_not_in(ids1, ids0), static_cast<std::size_t>(born))
            << "(" << t0 << ", " << t1 << "]";
        EXPECT_EQ(count_not_in(ids0, ids1), static_cast<std::size_t>(died))
            << "(" << t0 << ", " << t1 << "]";
        EXPECT_GT(born, 0);
    }
    // Counts over adjacent intervals add up, and an empty interval holds nothing.
    EXPECT_EQ(c.born_between(3.0, 5.0), c.born_between(3.0, 4.2) + c.born_between(4.2, 5.0));
    EXPECT_EQ(c.died_between(3.0, 5.0), c.died_between(3.0, 4.2) + c.died_between(4.2, 5.0));
    EXPECT_EQ(c.born_between(2.0, 2.0), 0);
}

TEST_F(ConveyorTest, BirthRateTimesResidenceIsTheSteadyCount) {
    // Little's law with the residence worked out from the drawn path: the mean lane runs
    // 9.6 m to the turn, a quarter circle of radius 0.5 m, then 9.5 m to the belt's end.
    const Conveyor& c = conveyor();
    const double residence = (9.6 + 0.25 * std::numbers::pi + 9.5) / kBeltSpeed;
    const double rate = static_cast<double>(c.born_between(0.0, 40.0)) / 40.0;
    EXPECT_NEAR(rate * residence, 25'000.0, 0.01 * 25'000.0);
    const double death_rate = static_cast<double>(c.died_between(0.0, 40.0)) / 40.0;
    EXPECT_NEAR(death_rate / rate, 1.0, 0.01);
}

TEST_F(ConveyorTest, HoldsAboutTwentyFiveThousandAndTheCountMovesEveryFewSteps) {
    const Conveyor& c = conveyor();
    EXPECT_NEAR(c.steady_state_count(), 25'000.0, 1e-6);
    EXPECT_LE(c.occupancy(), 0.95);
    std::vector<std::size_t> counts;
    double sum = 0.0;
    for (int step = 0; step <= 40; ++step) {
        const std::size_t n = c.particles(5.0 + 0.01 * step).size();
        EXPECT_NEAR(static_cast<double>(n), 25'000.0, 0.05 * 25'000.0) << "step " << step;
        counts.push_back(n);
        sum += static_cast<double>(n);
    }
    EXPECT_NEAR(sum / static_cast<double>(counts.size()), 25'000.0, 0.01 * 25'000.0);
    int changes = 0;
    for (std::size_t i = 1; i < counts.size(); ++i) {
        changes += counts[i] != counts[i - 1] ? 1 : 0;
    }
    EXPECT_GE(changes, 30);  // about 31 births and 31 deaths a step rarely cancel exactly
    // The run starts at steady state.
    EXPECT_NEAR(static_cast<double>(c.particles(0.0).size()), 25'000.0, 0.05 * 25'000.0);
}

TEST(Conveyor, ParticlesParameterSetsTheSteadyCount) {
    const Conveyor c(CaseParameters{5000, 3});
    EXPECT_NEAR(c.steady_state_count(), 5000.0, 1e-6);
    double sum = 0.0;
    for (int step = 0; step < 10; ++step) {
        sum += static_cast<double>(c.particles(2.0 + 0.37 * step).size());
    }
    EXPECT_NEAR(sum / 10.0, 5000.0, 0.05 * 5000.0);
}

TEST_F(ConveyorTest, VelocityIsTheTimeDerivativeOfPosition) {
    const Conveyor& c = conveyor();
    // Row 200 lands on the upper belt at t_impact: rows leave the outlet every 0.033 / 2.5 s
    // and fall 0.3 m first.
    const double t_impact = 200 * 0.033 / kBeltSpeed + std::sqrt(2.0 * 0.3 / 9.81);
    for (const double t : {0.8, 3.05, 4.21, 7.33, t_impact}) {
        const auto coarse = testing::central_difference_errors(c, t, 1e-4);
        const auto fine = testing::central_difference_errors(c, t, 0.5e-4);
        ASSERT_GT(coarse.size(), 23'000u) << "t = " << t;
        // A stencil that straddles a stage change (the impact on the upper belt, a change of
        // acceleration, the start or end of the turn) is not second order; these are few.
        const double p99_coarse = testing::quantile(coarse, 0.99);
        const double p99_fine = testing::quantile(fine, 0.99);
        EXPECT_GT(p99_coarse, 0.0) << "t = " << t;
        EXPECT_GE(p99_coarse / p99_fine, 3.0) << "t = " << t;
        const auto small =
            std::count_if(coarse.begin(), coarse.end(), [](double e) { return e <= 1e-6; });
        EXPECT_GE(static_cast<double>(small), 0.98 * static_cast<double>(coarse.size()))
            << "t = " << t;
        if (t == t_impact) {
            // The landing stops a 2.4 m/s fall at once, so the difference there is far off.
            const auto off =
                std::count_if(coarse.begin(), coarse.end(), [](double e) { return e > 0.5; });
            EXPECT_GT(off, 20);
            EXPECT_LE(off, 45);  // one row
        }
    }
}

TEST_F(ConveyorTest, SpheresNeverOverlap) {
    for (const double t : {0.0, 3.97, 4.19, 4.3, 11.11}) {
        auto s = conveyor().particles(t);
        const auto summary = testing::overlaps(s);
        EXPECT_EQ(summary.overlapping_pairs, 0u) << "t = " << t;
        EXPECT_EQ(summary.max_relative_overlap, 0.0) << "t = " << t;
        if (t == 4.19) {
            // The packing is tight: 12 % larger spheres would touch their neighbours, so the
            // check above has teeth.
            for (auto& r : s.radius) {
                r *= 1.12;
            }
            EXPECT_GT(testing::overlaps(s).overlapping_pairs, 100u);
        }
    }
}

TEST_F(ConveyorTest, DiametersAndIdsFollowTheSlots) {
    const auto s = conveyor().particles(6.6);
    double smallest = 1.0;
    double largest = 0.0;
    std::size_t ore = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        ASSERT_GE(2.0 * s.radius[i], kDiameterMin);
        ASSERT_LE(2.0 * s.radius[i], kDiameterMax);
        smallest = std::min(smallest, 2.0 * s.radius[i]);
        largest = std::max(largest, 2.0 * s.radius[i]);
        ASSERT_TRUE(s.material[i] == 1 || s.material[i] == 2);
        ore += s.material[i] == 1 ? 1 : 0;
        ASSERT_GT(s.id[i], 0);
        if (i > 0) {
            ASSERT_LT(s.id[i - 1], s.id[i]);  // ascending, hence unique
        }
    }
    EXPECT_LT(smallest, 0.0152);
    EXPECT_GT(largest, 0.0298);
    EXPECT_NEAR(static_cast<double>(ore) / static_cast<double>(s.size()), 0.7, 0.02);
    EXPECT_LT(s.id.back(), 100'000);  // a few seconds in, ids are still small
}

TEST_F(ConveyorTest, ParticlesOnTheBeltsRideThemAtBeltSpeed) {
    const Conveyor& c = conveyor();
    const auto& g = c.layout();
    for (const double t : {1.7, 9.9}) {
        const auto s = c.particles(t);
        std::size_t upper = 0;
        std::size_t lower = 0;
        std::size_t touching = 0;
        for (std::size_t i = 0; i < s.size(); ++i) {
            const glm::dvec3& p = s.position[i];
            const double r = s.radius[i];
            ASSERT_LT(p.y, g.lower_belt_end_y + 0.5 * 0.033);
            const bool on_upper = p.x > g.upper_landing_x && p.x < g.head_pulley_x - 0.02;
            const bool on_lower = p.y > g.lower_landing_y;
            if (!on_upper && !on_lower) {
                continue;
            }
            const double belt_z = on_upper ? g.upper_belt_z : g.lower_belt_z;
            const double lateral = on_upper ? p.y : p.x - g.lower_belt_x;
            ASSERT_LE(std::abs(lateral) + r, 0.5 * kBeltWidth) << "id " << s.id[i];
            ASSERT_GE(p.z - r, belt_z - 1e-12) << "id " << s.id[i];
            ASSERT_LT(p.z - r, belt_z + 5 * 0.033) << "id " << s.id[i];
            touching += std::abs(p.z - r - belt_z) < 1e-12 ? 1 : 0;
            ASSERT_NEAR(glm::length(s.velocity[i]), kBeltSpeed, 1e-12) << "id " << s.id[i];
            const glm::dvec3 direction = on_upper ? glm::dvec3{1, 0, 0} : glm::dvec3{0, 1, 0};
            ASSERT_NEAR(glm::dot(s.velocity[i], direction), kBeltSpeed, 1e-12);
            ASSERT_EQ(s.angular_velocity[i], glm::dvec3(0.0)) << "id " << s.id[i];
            (on_upper ? upper : lower) += 1;
        }
        EXPECT_GT(upper, 9000u);
        EXPECT_GT(lower, 9000u);
        EXPECT_GT(touching, 5000u);  // the bottom layer rests on the belt
    }
}

TEST_F(ConveyorTest, StreamTurnsInsideTheHoodWhileAirborne) {
    const Conveyor& c = conveyor();
    const auto& g = c.layout();
    const auto s = c.particles(8.0);
    std::size_t turning = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const glm::dvec3& p = s.position[i];
        const double omega = s.angular_velocity[i].z;
        if (omega == 0.0) {
            continue;
        }
        ++turning;
        // Turning at V / rho about the hood centre, so the rate says which arc it follows.
        const double rho = kBeltSpeed / omega;
        EXPECT_GT(rho, 0.29);
        EXPECT_LT(rho, 0.71);
        const double from_centre = glm::length(glm::dvec2(p.x - g.turn_x, p.y - g.turn_y));
        EXPECT_NEAR(from_centre, rho, 0.5 * 0.033);
        EXPECT_LT(from_centre + s.radius[i], g.hood_radius);
        EXPECT_GT(p.z - s.radius[i], g.lower_belt_z + 1e-3) << "id " << s.id[i];
        EXPECT_LT(s.velocity[i].z, 0.0) << "id " << s.id[i];
    }
    EXPECT_GT(turning, 500u);
}

// Counts surface nodes strictly inside some sphere.
std::size_t nodes_inside_spheres(const std::vector<Surface>& surfaces, const ParticleState& s) {
    constexpr double kCell = 0.04;
    auto key = [](double x, double y) {
        return (static_cast<std::int64_t>(std::floor(x / kCell)) + (1 << 20)) * (1 << 21) +
               static_cast<std::int64_t>(std::floor(y / kCell)) + (1 << 20);
    };
    std::unordered_multimap<std::int64_t, std::size_t> grid;
    for (std::size_t i = 0; i < s.size(); ++i) {
        grid.emplace(key(s.position[i].x, s.position[i].y), i);
    }
    std::size_t inside = 0;
    for (const auto& surface : surfaces) {
        for (const auto& n : surface.nodes) {
            for (int dx = -1; dx <= 1; ++dx) {
                for (int dy = -1; dy <= 1; ++dy) {
                    const auto range = grid.equal_range(key(n.x + dx * kCell, n.y + dy * kCell));
                    for (auto it = range.first; it != range.second; ++it) {
                        const std::size_t i = it->second;
                        inside += glm::length(n - s.position[i]) < s.radius[i] - 1e-9 ? 1 : 0;
                    }
                }
            }
        }
    }
    return inside;
}

TEST_F(ConveyorTest, SurfacesAreFixedAndClearOfTheStream) {
    const Conveyor& c = conveyor();
    const auto surfaces = c.surfaces(0.0);
    const std::vector<std::string> names{"hopper", "upper_belt", "hood", "spoon", "lower_belt"};
    ASSERT_EQ(surfaces.size(), names.size());
    for (std::size_t k = 0; k < surfaces.size(); ++k) {
        const Surface& surface = surfaces[k];
        EXPECT_EQ(surface.name, names[k]);
        EXPECT_EQ(surface.type, ensight::ElementType::quad4);
        EXPECT_GE(surface.element_count(), 200u) << surface.name;
        EXPECT_LE(surface.element_count(), 5000u) << surface.name;
        for (const auto n : surface.connectivity) {
            ASSERT_GE(n, 0);
            ASSERT_LT(static_cast<std::size_t>(n), surface.nodes.size());
        }
    }
    EXPECT_FALSE(c.surfaces_move());
    const auto later = c.surfaces(5.0);
    for (std::size_t k = 0; k < surfaces.size(); ++k) {
        EXPECT_EQ(later[k].nodes, surfaces[k].nodes);
    }
    for (const auto& n : surfaces[1].nodes) {
        ASSERT_EQ(n.z, c.layout().upper_belt_z);
    }
    for (const auto& n : surfaces[4].nodes) {
        ASSERT_EQ(n.z, c.layout().lower_belt_z);
    }
    for (const double t : {0.5, 4.02, 6.49}) {
        EXPECT_EQ(nodes_inside_spheres(surfaces, c.particles(t)), 0u) << "t = " << t;
    }
}

TEST(Conveyor, SameSeedSameRunOtherSeedOtherRocks) {
    const Conveyor a(CaseParameters{0, 7});
    const Conveyor b(CaseParameters{0, 7});
    const Conveyor other(CaseParameters{0, 8});
    const auto sa = a.particles(3.3);
    const auto sb = b.particles(3.3);
    ASSERT_EQ(sa.id, sb.id);
    EXPECT_EQ(sa.position, sb.position);
    EXPECT_EQ(sa.velocity, sb.velocity);
    EXPECT_EQ(sa.angular_velocity, sb.angular_velocity);
    EXPECT_EQ(sa.radius, sb.radius);
    EXPECT_EQ(sa.material, sb.material);
    EXPECT_EQ(a.born_between(1.0, 2.0), b.born_between(1.0, 2.0));

    const auto so = other.particles(3.3);
    std::unordered_map<std::int32_t, double> radius_of;
    for (std::size_t i = 0; i < so.size(); ++i) {
        radius_of[so.id[i]] = so.radius[i];
    }
    std::size_t common = 0;
    std::size_t differ = 0;
    for (std::size_t i = 0; i < sa.size(); ++i) {
        const auto it = radius_of.find(sa.id[i]);
        if (it != radius_of.end()) {
            ++common;
            differ += it->second != sa.radius[i] ? 1 : 0;
        }
    }
    EXPECT_GT(common, 15'000u);  // occupancy is 92 %, so most slots are filled in both
    EXPECT_EQ(differ, common);
    EXPECT_NE(sa.id, so.id);
}

TEST(Conveyor, RejectsCountsItCannotHoldAndTimesOutsideTheRun) {
    EXPECT_THROW(Conveyor(CaseParameters{-1, 1}), ValueError);
    const Conveyor c(CaseParameters{});
    const auto most = static_cast<std::int64_t>(c.capacity());
    EXPECT_NO_THROW(Conveyor(CaseParameters{most, 1}));
    try {
        [[maybe_unused]] const Conveyor too_many(CaseParameters{most + 1, 1});
        FAIL() << "no exception";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find(std::to_string(most)), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)c.particles(-0.01), ValueError);
    EXPECT_THROW((void)c.particles(std::nan("")), ValueError);
    EXPECT_THROW((void)c.particles(c.max_time() + 1.0), ValueError);
    EXPECT_THROW((void)c.born_between(2.0, 1.0), ValueError);
    EXPECT_THROW((void)c.died_between(-1.0, 1.0), ValueError);
    // The id limit leaves hours of run, and the last allowed time still gives valid ids.
    EXPECT_GT(c.max_time(), 8.0 * 3600.0);
    const auto last = c.particles(c.max_time());
    ASSERT_FALSE(last.id.empty());
    EXPECT_LT(last.id.back(), 100'000'000);
    EXPECT_GT(last.id.back(), 99'000'000);
}

TEST(Conveyor, DescriptionFitsOneLine) {
    const Conveyor c(CaseParameters{});
    EXPECT_LE(c.description().size(), 79u);
    EXPECT_NE(c.description().find("25000"), std::string::npos);
    EXPECT_EQ(c.name(), "conveyor");
}

}  // namespace
}  // namespace granary::generate
