// coarse_grain against independent truths: the kernel's integral, φ(0) at a particle on a voxel
// centre, a brute-force evaluation at random voxels, conservation of volume and mass, the box,
// time averages, and the analytic kinematics of generated rigid rotation and simple shear.
#include "filters/continuum/coarse_grain.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/error.h"
#include "filters/continuum/time_average.h"
#include "tests/continuum/cg_brute_force.h"

namespace granary::continuum {
namespace {

using testing::brute_force;
using testing::BruteParticle;

// Float arrays for CgParticles, owned.
struct Owned {
    std::vector<float> position, radius, mass, velocity, type;
    CgParticles view() const {
        CgParticles p;
        p.position = position;
        p.radius = radius;
        p.mass = mass;
        p.velocity = velocity;
        p.attributes.push_back({"type", 1, type});
        return p;
    }
};

Owned own(const std::vector<BruteParticle>& ps) {
    Owned o;
    for (const auto& p : ps) {
        for (int a = 0; a < 3; ++a) {
            o.position.push_back(static_cast<float>(p.x[a]));
            o.velocity.push_back(static_cast<float>(p.v[a]));
        }
        o.radius.push_back(static_cast<float>(p.r));
        o.mass.push_back(static_cast<float>(p.m));
        o.type.push_back(p.r > 0.0025 ? 2.0f : 1.0f);
    }
    return o;
}

// Rounds to float, as the grid sees them, so the brute force sees the same particles.
BruteParticle as_float(BruteParticle p) {
    for (int a = 0; a < 3; ++a) {
        p.x[a] = static_cast<float>(p.x[a]);
        p.v[a] = static_cast<float>(p.v[a]);
    }
    p.r = static_cast<float>(p.r);
    p.m = static_cast<float>(p.m);
    return p;
}

// A rough, collisional cloud: clustered polydisperse grains straddling the origin (negative
// indices), a mean shear flow plus large fluctuations, some exactly coincident.
std::vector<BruteParticle> rough_cloud(std::size_t n, std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-0.03, 0.05);
    std::uniform_real_distribution<double> radius(0.002, 0.003);
    std::normal_distribution<double> jitter(0.0, 0.4);
    std::vector<BruteParticle> ps;
    for (std::size_t i = 0; i < n; ++i) {
        BruteParticle p;
        p.x = {u(rng), u(rng), u(rng) * 0.5};
        if (i % 7 == 3 && !ps.empty())
            p.x = ps.back().x;  // coincident pair
        p.v = {2.0 * p.x[2] + jitter(rng), jitter(rng), 0.3 + jitter(rng)};
        p.r = radius(rng);
        p.m = 2500.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(p.r, 3);
        ps.push_back(as_float(p));
    }
    return ps;
}

const grid::VoxelGrid& named(const std::vector<grid::VoxelGrid>& grids, const std::string& name) {
    for (const auto& g : grids) {
        if (g.name == name)
            return g;
    }
    throw ValueError("no grid " + name);
}

std::array<double, 3> centre(const grid::Coord& v, double h) {
    return {v[0] * h, v[1] * h, v[2] * h};
}

void expect_close(double got, double want, double scale, const std::string& what) {
    EXPECT_LE(std::abs(got - want), 1e-5 * std::max(std::abs(want), scale))
        << what << ": got " << got << ", brute force " << want;
}

TEST(GaussianKernel, IntegratesToOneOverItsBall) {
    for (const double c : {1.5, 2.0, 3.0, 4.0}) {
        const GaussianKernel k{.width = 0.004, .cutoff = c};
        // Simpson's rule of 4π r² φ(r) over [0, C·W].
        const int n = 20000;
        const double h = k.reach() / n;
        double sum = 0.0;
        for (int i = 0; i <= n; ++i) {
            const double r = i * h;
            const double w = (i == 0 || i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
            const double f = i == n ? std::exp(-0.5 * c * c) / k.normalisation()
                                    : k(r * r);  // φ at the cut-off is its limit from inside
            sum += w * 4.0 * std::numbers::pi * r * r * f;
        }
        EXPECT_NEAR(sum * h / 3.0, 1.0, 1e-9) << "C = " << c;
        EXPECT_EQ(k(k.reach() * k.reach()), 0.0);
    }
}

TEST(CoarseGrain, ParticleOnAVoxelCentreGivesPhiOfZeroThere) {
    const double h = 0.002;
    const Owned o{.position = {5 * 0.002f, -3 * 0.002f, 7 * 0.002f},
                  .radius = {0.001f},
                  .mass = {0.5f},
                  .velocity = {1, 2, 3},
                  .type = {1}};
    CoarseGrainSettings s{.voxel_size = h,
                          .kernel = {.width = 0.003, .cutoff = 3.0},
                          .conserve = false,
                          .box = std::nullopt};
    const auto grids = coarse_grain(o.view(), parse_fields("number_density,density,velocity"), s);
    const double phi0 = 1.0 / s.kernel.normalisation();
    const auto at = [&](const char* name) {
        const grid::Coord v{static_cast<int>(std::lround(o.position[0] / h)),
                            static_cast<int>(std::lround(o.position[1] / h)),
                            static_cast<int>(std::lround(o.position[2] / h))};
        return named(grids, name).voxel(v[0], v[1], v[2]);
    };
    // The particle's float position is not exactly 5h: φ there is φ(|δ|) with δ ≲ 1e-9 m.
    EXPECT_NEAR(at("number_density"), phi0, 1e-6 * phi0);
    EXPECT_NEAR(at("density"), 0.5 * phi0, 1e-6 * phi0);
    EXPECT_FLOAT_EQ(named(grids, "velocity").voxel(5, -3, 7, 2), 3.0f);
}

TEST(CoarseGrain, EqualsABruteForceEvaluationAtRandomVoxels) {
    const auto ps = rough_cloud(3000, 7);
    const auto o = own(ps);
    const CoarseGrainSettings s{.voxel_size = 0.002,
                                .kernel = {.width = 0.003, .cutoff = 3.0},
                                .conserve = false,
                                .box = std::nullopt};
    const auto fields = parse_fields(
        "number_density,density,solid_fraction,momentum,velocity,granular_temperature,"
        "kinetic_stress,kinetic_pressure,mean:type");
    const auto grids = coarse_grain(o.view(), fields, s);
    const auto& topology = *grids.front().topology;
    ASSERT_GT(topology.active_voxel_count(), 30000U);
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> pick(-20, 30);
    int active = 0;
    for (int trial = 0; trial < 400; ++trial) {
        const grid::Coord v{pick(rng), pick(rng), pick(rng) / 2};
        const auto want = brute_force(ps, s.kernel, centre(v, s.voxel_size));
        ASSERT_EQ(grids.front().active(v[0], v[1], v[2]), want.active)
            << "voxel " << v[0] << " " << v[1] << " " << v[2];
        if (!want.active)
            continue;
        ++active;
        const auto f = [&](const char* n, int c = 0) {
            return double{named(grids, n).voxel(v[0], v[1], v[2], c)};
        };
        expect_close(f("number_density"), want.n, 0.0, "n");
        expect_close(f("density"), want.rho, 0.0, "rho");
        expect_close(f("solid_fraction"), want.nu, 0.0, "nu");
        for (int a = 0; a < 3; ++a) {
            expect_close(f("momentum", a), want.momentum[a], 1e-3 * want.rho, "momentum");
            expect_close(f("velocity", a), want.velocity[a], 1e-3, "velocity");
        }
        // The one-pass sums Σ m v v φ − ρ u u cancel down from the raw second moment: their
        // error is a rounding of that, not of the (possibly zero) fluctuation.
        const double raw =
            want.rho * (want.velocity[0] * want.velocity[0] + want.velocity[1] * want.velocity[1] +
                        want.velocity[2] * want.velocity[2]);
        expect_close(f("granular_temperature"), want.temperature, 1e-3 * raw / want.rho, "T");
        const double p = (want.stress[0] + want.stress[1] + want.stress[2]) / 3.0;
        expect_close(f("kinetic_pressure"), p, 1e-3 * raw, "pressure");
        const char* stress[] = {"kinetic_stress_xx", "kinetic_stress_yy", "kinetic_stress_zz",
                                "kinetic_stress_xy", "kinetic_stress_xz", "kinetic_stress_yz"};
        for (int c = 0; c < 6; ++c)
            expect_close(f(stress[c]), want.stress[c], 1e-3 * (p + raw), stress[c]);
        EXPECT_GE(f("mean:type"), 1.0 - 1e-6);
        EXPECT_LE(f("mean:type"), 2.0 + 1e-6);
    }
    EXPECT_GT(active, 100);
}

// Masses that are one density times the volumes give the solid fraction from the mass sums
// (one channel fewer): the same values as the brute force's Σ V φ.
TEST(CoarseGrain, AUniformGrainDensityGivesTheSolidFractionFromTheMassSums) {
    const auto ps = rough_cloud(2000, 5);
    const auto o = own(ps);
    auto view = o.view();
    view.grain_density = 2500.0;
    const CoarseGrainSettings s{.voxel_size = 0.002,
                                .kernel = {.width = 0.002, .cutoff = 3.0},
                                .conserve = false,
                                .box = std::nullopt};
    const auto grids = coarse_grain(view, parse_fields("solid_fraction,density"), s);
    std::mt19937 rng(9);
    std::uniform_int_distribution<int> pick(-15, 25);
    int active = 0;
    for (int trial = 0; trial < 300; ++trial) {
        const grid::Coord v{pick(rng), pick(rng), pick(rng) / 2};
        const auto want = brute_force(ps, s.kernel, centre(v, s.voxel_size));
        ASSERT_EQ(grids[0].active(v[0], v[1], v[2]), want.active);
        if (want.active) {
            ++active;
            expect_close(grids[0].voxel(v[0], v[1], v[2]), want.nu, 0.0, "nu");
            expect_close(grids[1].voxel(v[0], v[1], v[2]), want.rho, 0.0, "rho");
        }
    }
    EXPECT_GT(active, 50);
}

double total(const grid::VoxelGrid& g) {
    double sum = 0.0;
    for (const float v : g.values)
        sum += v;
    return sum * std::pow(g.voxel_size(), 3);
}

TEST(CoarseGrain, ConservesVolumeAndMassForWidthsOfHalfAVoxelAndMore) {
    const auto ps = rough_cloud(2000, 11);
    const auto o = own(ps);
    double volume = 0.0, mass = 0.0;
    for (const auto& p : ps) {
        volume += 4.0 / 3.0 * std::numbers::pi * std::pow(p.r, 3);
        mass += p.m;
    }
    const double h = 0.002;
    for (const double w : {0.5 * h, h, 2.0 * h}) {
        CoarseGrainSettings s{.voxel_size = h,
                              .kernel = {.width = w, .cutoff = 3.0},
                              .conserve = false,
                              .box = std::nullopt};
        const auto grids = coarse_grain(o.view(), parse_fields("solid_fraction,density"), s);
        EXPECT_NEAR(total(grids[0]), volume, 1e-3 * volume) << "W = " << w;
        EXPECT_NEAR(total(grids[1]), mass, 1e-3 * mass) << "W = " << w;
        s.conserve = true;
        const auto exact = coarse_grain(o.view(), parse_fields("solid_fraction"), s);
        EXPECT_NEAR(total(exact[0]), volume, 1e-6 * volume) << "W = " << w << ", conserve";
    }
    // Narrower than half a voxel the continuous weights miss mass; --conserve does not.
    CoarseGrainSettings narrow{.voxel_size = h,
                               .kernel = {.width = 0.3 * h, .cutoff = 3.0},
                               .conserve = true,
                               .box = std::nullopt};
    EXPECT_NEAR(total(coarse_grain(o.view(), parse_fields("solid_fraction"), narrow)[0]), volume,
                1e-6 * volume);
}

TEST(CoarseGrain, TheBoxKeepsExactlyItsVoxelsAndTheirValues) {
    const auto o = own(rough_cloud(1500, 5));
    CoarseGrainSettings s{.voxel_size = 0.002,
                          .kernel = {.width = 0.003, .cutoff = 3.0},
                          .conserve = false,
                          .box = std::nullopt};
    const auto fields = parse_fields("solid_fraction,velocity");
    const auto all = coarse_grain(o.view(), fields, s);
    s.box = std::array<double, 6>{-0.01, 0.0, 0.0, 0.021, 0.0105, 0.011};
    const auto boxed = coarse_grain(o.view(), fields, s);
    std::uint64_t inside = 0;
    for (int i = -12; i <= 14; ++i) {
        for (int j = -3; j <= 8; ++j) {
            for (int k = -3; k <= 8; ++k) {
                const bool in = i >= -5 && i <= 10 && j >= 0 && j <= 5 && k >= 0 && k <= 5;
                ASSERT_EQ(boxed[0].active(i, j, k), in && all[0].active(i, j, k));
                inside += boxed[0].active(i, j, k) ? 1 : 0;
                EXPECT_EQ(boxed[0].voxel(i, j, k), in ? all[0].voxel(i, j, k) : 0.0f);
                EXPECT_EQ(boxed[1].voxel(i, j, k, 1), in ? all[1].voxel(i, j, k, 1) : 0.0f);
            }
        }
    }
    EXPECT_EQ(inside, boxed[0].topology->active_voxel_count());
}

TEST(CoarseGrain, RefusesFieldsTheParticlesCannotGive) {
    Owned o = own(rough_cloud(10, 1));
    o.velocity.clear();
    const CoarseGrainSettings s{.voxel_size = 0.002,
                                .kernel = {.width = 0.003, .cutoff = 3.0},
                                .conserve = false,
                                .box = std::nullopt};
    EXPECT_THROW((void)coarse_grain(o.view(), parse_fields("velocity"), s), ValueError);
    EXPECT_THROW((void)coarse_grain(o.view(), parse_fields("mean:colour"), s), ValueError);
    EXPECT_THROW((void)parse_fields("solid_fraction,speed"), ValueError);
    EXPECT_THROW((void)coarse_grain(o.view(), parse_fields("density"),
                                    {.voxel_size = 1e-6,
                                     .kernel = {.width = 0.003, .cutoff = 3.0},
                                     .conserve = false,
                                     .box = std::nullopt}),
                 ValueError);
}

TEST(TimeAverage, AveragesDensitiesOverEveryStepAndIntensiveFieldsWhereActive) {
    const CoarseGrainSettings s{.voxel_size = 0.002,
                                .kernel = {.width = 0.002, .cutoff = 3.0},
                                .conserve = false,
                                .box = std::nullopt};
    const auto fields = parse_fields("solid_fraction,velocity");
    std::vector<std::vector<grid::VoxelGrid>> steps;
    TimeAverage average(fields, s.voxel_size);
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        steps.push_back(coarse_grain(own(rough_cloud(300, seed)).view(), fields, s));
        average.add(steps.back());
    }
    const auto mean = average.result();
    for (int i = -15; i <= 25; i += 2) {
        for (int j = -15; j <= 25; j += 3) {
            for (int k = -8; k <= 13; k += 2) {
                double nu = 0.0, vx = 0.0;
                int active = 0;
                for (const auto& g : steps) {
                    nu += g[0].voxel(i, j, k);
                    vx += g[1].voxel(i, j, k, 0);
                    active += g[0].active(i, j, k) ? 1 : 0;
                }
                ASSERT_EQ(mean[0].active(i, j, k), active > 0);
                EXPECT_NEAR(mean[0].voxel(i, j, k), nu / 3.0, 1e-6);
                EXPECT_NEAR(mean[1].voxel(i, j, k, 0), active ? vx / active : 0.0, 1e-5);
            }
        }
    }
}

TEST(TimeAverage, WindowsAreCentredAndStayInsideTheStore) {
    EXPECT_EQ(window_around(10, 5, 100), std::make_pair(std::size_t{8}, std::size_t{12}));
    EXPECT_EQ(window_around(10, 4, 100), std::make_pair(std::size_t{9}, std::size_t{12}));
    EXPECT_EQ(window_around(0, 5, 100), std::make_pair(std::size_t{0}, std::size_t{4}));
    EXPECT_EQ(window_around(99, 5, 100), std::make_pair(std::size_t{95}, std::size_t{99}));
    EXPECT_EQ(window_around(1, 9, 3), std::make_pair(std::size_t{0}, std::size_t{2}));
    EXPECT_THROW((void)window_around(1, 0, 3), ValueError);
}

}  // namespace
}  // namespace granary::continuum
