#include "tools/generate/spouted_bed.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <set>

#include "core/error.h"
#include "tests/generate/kinematics_checks.h"
#include "tools/generate/random.h"

namespace granary::generate {
namespace {

using Stage = SpoutedBed::Stage;

// The chamber as the case's brief gives it, written out here rather than taken from the code.
constexpr double kHalfWidth = 0.076;
constexpr double kDepth = 0.015;
constexpr double kHeight = 0.4;
constexpr double kNozzle = 0.0095;
constexpr double kConeTop = kHalfWidth - kNozzle;
constexpr double kRadius = 0.0015;
constexpr double kDiameter = 2.0 * kRadius;
constexpr double kGravity = 9.81;

double wall_half_width(double z) {
    return z < kConeTop ? kNozzle + z : kHalfWidth;
}

SpoutedBed make_bed(std::int64_t particles = 0, std::uint64_t seed = 1) {
    return SpoutedBed(CaseParameters{particles, seed});
}

// Times spread over more than one loop period, none of them special.
std::vector<double> sample_times(const SpoutedBed& bed, int count) {
    std::vector<double> times;
    times.reserve(static_cast<std::size_t>(count));
    for (int i = 0; i < count; ++i) {
        times.push_back(0.0137 + 1.3 * bed.period() * i / count);
    }
    return times;
}

TEST(SpoutedBed, HasExactlyTheRequestedParticlesWithAscendingIds) {
    for (const std::int64_t n : {std::int64_t{0}, std::int64_t{2000}, std::int64_t{4321}}) {
        const auto bed = make_bed(n);
        const std::size_t expected = n == 0 ? 5000 : static_cast<std::size_t>(n);
        for (const double t : {0.0, 0.37, 1.234, 10.5, -2.0}) {
            const auto s = bed.particles(t);
            ASSERT_EQ(s.size(), expected) << "n = " << n << ", t = " << t;
            ASSERT_EQ(s.position.size(), expected);
            ASSERT_EQ(s.velocity.size(), expected);
            ASSERT_EQ(s.angular_velocity.size(), expected);
            ASSERT_EQ(s.radius.size(), expected);
            ASSERT_EQ(s.material.size(), expected);
            std::size_t tracers = 0;
            for (std::size_t i = 0; i < s.size(); ++i) {
                ASSERT_EQ(s.id[i], static_cast<std::int32_t>(i + 1));
                ASSERT_DOUBLE_EQ(s.radius[i], kRadius);
                ASSERT_TRUE(s.material[i] == 1 || s.material[i] == 2);
                tracers += s.material[i] == 2 ? 1 : 0;
            }
            EXPECT_EQ(tracers,
                      static_cast<std::size_t>(std::llround(0.05 * static_cast<double>(expected))));
        }
        EXPECT_LE(bed.description().size(), 79u);
    }
}

TEST(SpoutedBed, VelocityIsTheTimeDerivativeOfPosition) {
    const auto bed = make_bed();
    constexpr double h = 1e-4;
    std::vector<double> entrainment_h, entrainment_h2;
    for (const double t : sample_times(bed, 8)) {
        const auto coarse = testing::central_difference_errors(bed, t, h);
        const auto fine = testing::central_difference_errors(bed, t, h / 2.0);
        ASSERT_EQ(coarse.size(), 5000u);
        ASSERT_EQ(fine.size(), 5000u);
        // Only a particle within h of a stage change (the fountain landing, the pick-up by the
        // jet) sees a kink in its path.
        const auto small =
            std::count_if(coarse.begin(), coarse.end(), [](double e) { return e < 1e-4; });
        EXPECT_GE(static_cast<double>(small), 0.98 * 5000.0) << "t = " << t;
        // Annulus, spout and fountain paths are polynomials of degree ≤ 2, whose central
        // difference is exact, and they hold over 99 % of the particles: the 99th percentile is
        // then rounding alone (~1e-12 m/s), which grows rather than shrinks as h halves.
        const double p99_coarse = testing::quantile(coarse, 0.99);
        const double p99_fine = testing::quantile(fine, 0.99);
        EXPECT_TRUE(p99_fine <= p99_coarse / 3.0 || p99_coarse < 1e-9)
            << "t = " << t << ": p99 " << p99_coarse << " then " << p99_fine;
        // The entrainment move is a cubic, so it shows the second-order truncation error.
        const auto stage = bed.stages(t);
        for (std::size_t i = 0; i < stage.size(); ++i) {
            if (stage[i] == Stage::entrainment) {
                entrainment_h.push_back(coarse[i]);
                entrainment_h2.push_back(fine[i]);
            }
        }
    }
    ASSERT_GE(entrainment_h.size(), 50u);
    const double e_coarse = testing::quantile(entrainment_h, 0.99);
    const double e_fine = testing::quantile(entrainment_h2, 0.99);
    EXPECT_GT(e_coarse, 1e-8);  // a real truncation error, not rounding
    EXPECT_LE(e_fine, e_coarse / 3.0) << e_coarse << " then " << e_fine;
    RecordProperty("entrainment_p99_error_h", fmt::format("{:.3g}", e_coarse));
    RecordProperty("entrainment_p99_error_h2", fmt::format("{:.3g}", e_fine));
}

TEST(SpoutedBed, EveryParticleStaysInsideTheChamber) {
    for (const std::int64_t n :
         {std::int64_t{0}, std::int64_t{1121}, std::int64_t{2000}, std::int64_t{12480}}) {
        const auto bed = make_bed(n, 7);
        for (const double t : sample_times(bed, 60)) {
            const auto s = bed.particles(t);
            for (std::size_t i = 0; i < s.size(); ++i) {
                ASSERT_TRUE(bed.inside_chamber(s.position[i], s.radius[i]))
                    << "n = " << n << ", t = " << t << ", id " << s.id[i] << " at ("
                    << s.position[i].x << ", " << s.position[i].y << ", " << s.position[i].z << ")";
            }
        }
    }
}

TEST(SpoutedBed, InsideChamberFollowsTheWalls) {
    const auto bed = make_bed();
    const double y = kDepth / 2.0;
    // Column walls and plates.
    EXPECT_TRUE(bed.inside_chamber({kHalfWidth - kRadius, y, 0.2}, kRadius));
    EXPECT_FALSE(bed.inside_chamber({kHalfWidth - 0.9 * kRadius, y, 0.2}, kRadius));
    EXPECT_FALSE(bed.inside_chamber({-kHalfWidth + 0.9 * kRadius, y, 0.2}, kRadius));
    EXPECT_TRUE(bed.inside_chamber({0.0, kRadius, 0.2}, kRadius));
    EXPECT_FALSE(bed.inside_chamber({0.0, 0.9 * kRadius, 0.2}, kRadius));
    EXPECT_FALSE(bed.inside_chamber({0.0, kDepth - 0.9 * kRadius, 0.2}, kRadius));
    EXPECT_FALSE(bed.inside_chamber({0.0, y, kHeight - 0.9 * kRadius}, kRadius));
    // A sphere resting on the 45° hopper wall has its centre √2 r inside it along x.
    const double z = 0.03;
    const double touching = wall_half_width(z) - std::numbers::sqrt2 * kRadius;
    EXPECT_TRUE(bed.inside_chamber({touching - 1e-6, y, z}, kRadius));
    EXPECT_FALSE(bed.inside_chamber({touching + 1e-5, y, z}, kRadius));
    EXPECT_FALSE(bed.inside_chamber({-touching - 1e-5, y, z}, kRadius));
    // The nozzle slot is open: a sphere may sit in it, but not on its lip.
    EXPECT_TRUE(bed.inside_chamber({0.0, y, 0.0}, kRadius));
    EXPECT_TRUE(bed.inside_chamber({kNozzle - kRadius, y, -0.002}, kRadius));
    EXPECT_FALSE(bed.inside_chamber({kNozzle - 0.5 * kRadius, y, -0.002}, kRadius));
    EXPECT_FALSE(bed.inside_chamber({kNozzle + 0.5 * kRadius, y, 0.0005}, kRadius));
}

TEST(SpoutedBed, GasFieldIsADivergenceFreeJet) {
    const auto bed = make_bed();
    Random random(42);
    constexpr double dx = 1e-6;
    const glm::dvec3 ex{dx, 0.0, 0.0};
    const glm::dvec3 ez{0.0, 0.0, dx};
    for (int i = 0; i < 2000; ++i) {
        const double z = random.uniform(0.001, kHeight);
        const double x = random.uniform(-1.0, 1.0) * wall_half_width(z);
        const glm::dvec3 p{x, random.uniform(0.0, kDepth), z};
        const double t = random.uniform(0.0, 1.0);
        const glm::dvec3 u = bed.gas_velocity(p, t);
        ASSERT_EQ(u.y, 0.0);
        const double dux = (bed.gas_velocity(p + ex, t).x - bed.gas_velocity(p - ex, t).x) / dx;
        const double duz = (bed.gas_velocity(p + ez, t).z - bed.gas_velocity(p - ez, t).z) / dx;
        const double divergence = 0.5 * (dux + duz);
        // |u|/σ is the size of each velocity gradient; σ(z) = σ0 + α z.
        const double scale = std::max(glm::length(u), 1e-3) / (kNozzle + 0.1 * z);
        ASSERT_LT(std::abs(divergence), 1e-5 * scale) << "at (" << x << ", " << z << ")";
        // u_x = −∂ψ/∂z, u_z = ∂ψ/∂x.
        const double psi_x =
            (bed.gas_streamfunction(p + ex, t) - bed.gas_streamfunction(p - ex, t)) / (2 * dx);
        const double psi_z =
            (bed.gas_streamfunction(p + ez, t) - bed.gas_streamfunction(p - ez, t)) / (2 * dx);
        ASSERT_NEAR(u.z, psi_x, 1e-6 * std::max(std::abs(u.z), 1.0));
        ASSERT_NEAR(u.x, -psi_z, 1e-6 * std::max(std::abs(u.z), 1.0));
    }
    // 20 m/s on the nozzle centreline, pulsing ±10 % at 5 Hz.
    EXPECT_NEAR(bed.gas_velocity({0.0, 0.0075, 0.0}, 0.0).z, 20.0, 0.2);
    EXPECT_NEAR(bed.gas_velocity({0.0, 0.0075, 0.0}, 0.05).z, 22.0, 0.22);
    EXPECT_NEAR(bed.gas_velocity({0.0, 0.0075, 0.0}, 0.15).z, 18.0, 0.18);
    EXPECT_NEAR(bed.gas_velocity({0.0, 0.0075, 0.0}, 0.2).z, 20.0, 0.2);
    // The same gas flow rate crosses every height: the integral of u_z over x is Q(t).
    const double q = 2.0 * bed.gas_streamfunction({1.0, 0.0, 0.0}, 0.05);
    for (const double z : {0.0, 0.05, 0.2, 0.4}) {
        double flux = 0.0;
        constexpr int steps = 4000;
        const double half = 1.0;
        for (int k = 0; k < steps; ++k) {
            const double x = -half + 2.0 * half * (k + 0.5) / steps;
            flux += bed.gas_velocity({x, 0.0, z}, 0.05).z * 2.0 * half / steps;
        }
        EXPECT_NEAR(flux, q, 1e-6 * q) << "z = " << z;
    }
    // The jet spreads: u_x points away from the axis above the nozzle.
    EXPECT_GT(bed.gas_velocity({0.01, 0.0, 0.1}, 0.0).x, 0.0);
    EXPECT_LT(bed.gas_velocity({-0.01, 0.0, 0.1}, 0.0).x, 0.0);

    const auto surfaces = bed.surfaces(0.0);
    const auto fields = bed.node_fields(0.3, surfaces);
    ASSERT_EQ(fields.size(), 1u);
    EXPECT_EQ(fields[0].name, "gas_velocity");
    ASSERT_EQ(fields[0].values.size(), surfaces.size());
    for (std::size_t i = 0; i < surfaces.size(); ++i) {
        ASSERT_EQ(fields[0].values[i].size(), surfaces[i].nodes.size());
        for (std::size_t j = 0; j < surfaces[i].nodes.size(); j += 37) {
            EXPECT_EQ(fields[0].values[i][j], bed.gas_velocity(surfaces[i].nodes[j], 0.3));
        }
    }
}

// The particles of `s` for which `keep` holds.
template <typename Keep>
ParticleState select(const ParticleState& s, Keep keep) {
    ParticleState out;
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (keep(s.position[i])) {
            out.push_back(s.id[i], s.position[i], s.velocity[i], s.angular_velocity[i], s.radius[i],
                          s.material[i]);
        }
    }
    return out;
}

TEST(SpoutedBed, NoOverlapInTheCylindricalAnnulus) {
    const auto bed = make_bed();
    const double top = bed.bed_height();
    ASSERT_GT(top, kConeTop + 5 * kDiameter);
    // The annulus above the hopper, up to just over the bed surface where the fountain lands.
    // Higher up, rising and falling fountain paths cross, so particles there may overlap.
    const auto in_annulus = [top](const glm::dvec3& p) {
        return p.z > kConeTop && p.z <= top + kDiameter && std::abs(p.x) > kNozzle + kDiameter;
    };
    const auto in_cone = [](const glm::dvec3& p) { return p.z <= kConeTop; };
    const auto in_fountain = [top](const glm::dvec3& p) { return p.z > top + kDiameter; };
    std::size_t pairs_all = 0;
    std::size_t pairs_cone = 0;
    std::size_t pairs_fountain = 0;
    double worst = 0.0;
    const auto times = sample_times(bed, 10);
    for (const double t : times) {
        const auto s = bed.particles(t);
        const auto annulus = select(s, in_annulus);
        ASSERT_GT(annulus.size(), 500u);
        const auto inside = testing::overlaps(annulus);
        EXPECT_EQ(inside.overlapping_pairs, 0u)
            << "t = " << t << ", worst " << inside.max_relative_overlap;
        const auto all = testing::overlaps(s);
        pairs_all += all.overlapping_pairs;
        worst = std::max(worst, all.max_relative_overlap);
        pairs_cone += testing::overlaps(select(s, in_cone)).overlapping_pairs;
        pairs_fountain += testing::overlaps(select(s, in_fountain)).overlapping_pairs;
    }
    const auto per_particle = [&times](std::size_t pairs) {
        return static_cast<double>(pairs) / static_cast<double>(times.size() * 5000);
    };
    // Overlap is expected where the lanes converge in the hopper, at the spout base and in the
    // fountain; this bound only guards against a gross change.
    EXPECT_LT(per_particle(pairs_all), 3.0);
    EXPECT_GT(per_particle(pairs_cone), 0.8 * per_particle(pairs_all));
    RecordProperty("overlapping_pairs_per_particle",
                   fmt::format("{:.3f}", per_particle(pairs_all)));
    RecordProperty("hopper_pairs_per_particle", fmt::format("{:.3f}", per_particle(pairs_cone)));
    RecordProperty("fountain_pairs_per_particle",
                   fmt::format("{:.4f}", per_particle(pairs_fountain)));
    RecordProperty("max_relative_overlap", fmt::format("{:.3f}", worst));
}

TEST(SpoutedBed, ParticlesCirculateWithThePeriod) {
    const auto bed = make_bed();
    // 32 slots of 1.05 d at 25 mm/s in the fullest lane: T = 32 · 0.126 s.
    EXPECT_NEAR(bed.period(), 32 * 1.05 * kDiameter / 0.025, 1e-12);
    const double period = bed.period();
    for (const double t : {0.2, 1.7, 3.3}) {
        const auto a = bed.particles(t);
        const auto b = bed.particles(t + period);
        const auto c = bed.particles(t + 0.5 * period);
        std::size_t moved = 0;
        for (std::size_t i = 0; i < a.size(); ++i) {
            ASSERT_LT(glm::length(a.position[i] - b.position[i]), 1e-9) << "id " << a.id[i];
            ASSERT_LT(glm::length(a.velocity[i] - b.velocity[i]), 1e-6) << "id " << a.id[i];
            moved += glm::length(a.position[i] - c.position[i]) > kDiameter ? 1 : 0;
        }
        EXPECT_GT(moved, 4900u);
    }
    // Finite differences of positions, classified by where the particles are: up the spout at
    // U_s, down the annulus at u_a.
    constexpr double h = 1e-3;
    std::size_t rising = 0;
    std::size_t sinking = 0;
    for (const double t : sample_times(bed, 6)) {
        const auto before = bed.particles(t - h);
        const auto now = bed.particles(t);
        const auto after = bed.particles(t + h);
        for (std::size_t i = 0; i < now.size(); ++i) {
            const glm::dvec3 p = now.position[i];
            const glm::dvec3 v = (after.position[i] - before.position[i]) / (2.0 * h);
            const bool away = p.z > 0.02 && p.z < bed.bed_height() - 0.005;
            if (away && std::abs(p.x) < kNozzle) {
                ++rising;
                ASSERT_NEAR(v.z, 1.2, 1e-9);
                ASSERT_NEAR(v.x, 0.0, 1e-9);
            } else if (away && std::abs(p.x) > kNozzle + kRadius) {
                ++sinking;
                ASSERT_NEAR(v.z, -0.025, 1e-9);
                ASSERT_LE(std::abs(v.x), 0.025);
            }
        }
    }
    EXPECT_GT(rising, 100u);
    EXPECT_GT(sinking, 20000u);
    // The fountain reaches U_s²/2g above the bed and stays below the lid.
    double apex = 0.0;
    for (int i = 0; i < 400; ++i) {
        const auto s = bed.particles(period * i / 400.0);
        for (const auto& p : s.position) {
            apex = std::max(apex, p.z);
        }
    }
    EXPECT_NEAR(apex, bed.bed_height() + 1.2 * 1.2 / (2 * kGravity), 0.002);
    EXPECT_LT(apex + kRadius, kHeight);
}

TEST(SpoutedBed, SpinOnlyInTheFountain) {
    const auto bed = make_bed();
    std::set<double> spins;
    std::size_t flying = 0;
    for (const double t : sample_times(bed, 5)) {
        const auto s = bed.particles(t);
        const auto stage = bed.stages(t);
        ASSERT_EQ(stage.size(), s.size());
        for (std::size_t i = 0; i < s.size(); ++i) {
            const glm::dvec3 w = s.angular_velocity[i];
            ASSERT_EQ(w.x, 0.0);
            ASSERT_EQ(w.z, 0.0);
            if (stage[i] == Stage::fountain) {
                ++flying;
                ASSERT_LE(std::abs(w.y), 50.0);
                spins.insert(w.y);
                ASSERT_GE(s.position[i].z, bed.bed_height() - 1e-12);
            } else {
                ASSERT_EQ(w.y, 0.0);
            }
        }
    }
    EXPECT_GT(flying, 500u);
    EXPECT_GT(spins.size(), flying / 2);
}

// Signed volume of a hexa8 from six tetrahedra around its 0–6 diagonal.
double hexa_volume(const std::vector<glm::dvec3>& n, const std::int32_t* c, double* smallest) {
    static constexpr int kTets[6][4] = {{0, 1, 2, 6}, {0, 2, 3, 6}, {0, 3, 7, 6},
                                        {0, 7, 4, 6}, {0, 4, 5, 6}, {0, 5, 1, 6}};
    double volume = 0.0;
    for (const auto& tet : kTets) {
        const glm::dvec3 a = n[c[tet[0]]];
        const double v =
            glm::dot(n[c[tet[1]]] - a, glm::cross(n[c[tet[2]]] - a, n[c[tet[3]]] - a)) / 6.0;
        *smallest = std::min(*smallest, v);
        volume += v;
    }
    return volume;
}

TEST(SpoutedBed, SurfacesAreWallsAndAFluidMeshFillingTheChamber) {
    const auto bed = make_bed();
    EXPECT_FALSE(bed.surfaces_move());
    const auto surfaces = bed.surfaces(0.0);
    ASSERT_EQ(surfaces.size(), 2u);
    const Surface& walls = surfaces[0];
    const Surface& fluid = surfaces[1];
    EXPECT_EQ(walls.name, "walls");
    EXPECT_EQ(walls.type, ensight::ElementType::quad4);
    EXPECT_EQ(fluid.name, "fluid");
    ASSERT_EQ(fluid.type, ensight::ElementType::hexa8);
    EXPECT_EQ(fluid.element_count(), 16u * 2u * 60u);
    const auto surfaces_later = bed.surfaces(1.5);
    EXPECT_EQ(surfaces_later[1].nodes, fluid.nodes);

    // Every hexahedron is right-handed, and together they fill the chamber exactly.
    double total = 0.0;
    double smallest = 1.0;
    for (std::size_t e = 0; e < fluid.element_count(); ++e) {
        total += hexa_volume(fluid.nodes, &fluid.connectivity[8 * e], &smallest);
    }
    EXPECT_GT(smallest, 0.0);
    const double area =
        (2 * kNozzle + 2 * kHalfWidth) / 2 * kConeTop + 2 * kHalfWidth * (kHeight - kConeTop);
    EXPECT_NEAR(total, area * kDepth, 1e-12 * area * kDepth);

    // Nodes lie inside the chamber, and the outermost node of each row on the side walls.
    for (const auto& p : fluid.nodes) {
        ASSERT_TRUE(bed.inside_chamber(p, 0.0)) << p.x << ", " << p.y << ", " << p.z;
        ASSERT_LE(std::abs(p.x), wall_half_width(p.z) + 1e-15);
    }
    for (std::size_t row = 0; row < fluid.nodes.size(); row += 17) {
        const glm::dvec3 left = fluid.nodes[row];
        const glm::dvec3 right = fluid.nodes[row + 16];
        EXPECT_NEAR(left.x, -wall_half_width(left.z), 1e-15);
        EXPECT_NEAR(right.x, wall_half_width(right.z), 1e-15);
    }

    // Wall nodes lie on the chamber boundary, and every quad faces out of the chamber.
    for (const auto& p : walls.nodes) {
        const bool on_side = std::abs(std::abs(p.x) - wall_half_width(p.z)) < 1e-15;
        const bool on_plate = p.y == 0.0 || std::abs(p.y - kDepth) < 1e-15;
        ASSERT_TRUE(on_side || on_plate) << p.x << ", " << p.y << ", " << p.z;
        ASSERT_TRUE(bed.inside_chamber(p, 0.0));
    }
    double wall_area = 0.0;
    for (std::size_t e = 0; e < walls.element_count(); ++e) {
        const std::int32_t* c = &walls.connectivity[4 * e];
        const glm::dvec3 p0 = walls.nodes[c[0]];
        const glm::dvec3 centre =
            (p0 + walls.nodes[c[1]] + walls.nodes[c[2]] + walls.nodes[c[3]]) / 4.0;
        const glm::dvec3 normal = glm::cross(walls.nodes[c[1]] - p0, walls.nodes[c[3]] - p0);
        EXPECT_GT(glm::dot(normal, centre - glm::dvec3{0.0, kDepth / 2, centre.z}), 0.0)
            << "quad " << e;
        wall_area +=
            0.5 * (glm::length(glm::cross(walls.nodes[c[1]] - p0, walls.nodes[c[2]] - p0)) +
                   glm::length(glm::cross(walls.nodes[c[2]] - p0, walls.nodes[c[3]] - p0)));
    }
    // Two plates, two column walls and two hopper walls of slant length √2 h_c.
    const double expected_area =
        2 * area + 2 * kDepth * (kHeight - kConeTop) + 2 * kDepth * std::numbers::sqrt2 * kConeTop;
    EXPECT_NEAR(wall_area, expected_area, 1e-12 * expected_area);
}

TEST(SpoutedBed, IsDeterministicAndRejectsBadCounts) {
    const auto a = make_bed(3000, 11).particles(2.5);
    const auto b = make_bed(3000, 11).particles(2.5);
    const auto c = make_bed(3000, 12).particles(2.5);
    EXPECT_EQ(a.position, b.position);
    EXPECT_EQ(a.velocity, b.velocity);
    EXPECT_EQ(a.angular_velocity, b.angular_velocity);
    EXPECT_EQ(a.material, b.material);
    EXPECT_NE(a.position, c.position);
    EXPECT_NE(a.material, c.material);

    // 160 lanes: 8 slots in the fullest lane give the shallowest bed allowed (15 mm or more),
    // 78 slots the deepest (its surface at most 0.6 of the column height).
    for (const std::int64_t n : {std::int64_t{-5}, std::int64_t{1}, std::int64_t{159},
                                 std::int64_t{1120}, std::int64_t{12481}, std::int64_t{1} << 40}) {
        EXPECT_THROW(make_bed(n), ValueError) << "n = " << n;
    }
    const auto shallow = make_bed(1121);
    EXPECT_GE(shallow.bed_height() - shallow.bed_bottom(), 0.015);
    EXPECT_LE(make_bed(12480).bed_height(), 0.24);
    try {
        make_bed(100);
        FAIL() << "100 particles were accepted";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("1121 to 12480 particles"), std::string::npos)
            << e.what();
    }
}

TEST(SpoutedBed, ParticlesAreCheap) {
    const auto bed = make_bed();
    const auto start = std::chrono::steady_clock::now();
    std::size_t total = 0;
    for (int i = 0; i < 20; ++i) {
        total += bed.particles(0.01 * i).size();
    }
    const std::chrono::duration<double, std::milli> elapsed =
        std::chrono::steady_clock::now() - start;
    EXPECT_EQ(total, 20u * 5000u);
    RecordProperty("milliseconds_per_call", fmt::format("{:.3f}", elapsed.count() / 20));
}

}  // namespace
}  // namespace granary::generate
