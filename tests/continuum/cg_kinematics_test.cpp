// Coarse-grained kinematics of generated runs whose continuum is known exactly: a rigidly
// rotating bed (velocity ω × r, granular temperature from the velocity's variation across the
// kernel only) and plane shear (the linear profile).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "filters/continuum/coarse_grain.h"
#include "tools/generate/rigid_rotation.h"
#include "tools/generate/simple_shear.h"

namespace granary::continuum {
namespace {

struct CaseParticles {
    std::vector<float> position, radius, mass, velocity;
    CgParticles view() const {
        return {.position = position,
                .radius = radius,
                .mass = mass,
                .velocity = velocity,
                .angular_velocity = {},
                .attributes = {}};
    }
};

CaseParticles from_state(const generate::ParticleState& s) {
    CaseParticles p;
    for (std::size_t i = 0; i < s.size(); ++i) {
        for (int a = 0; a < 3; ++a) {
            p.position.push_back(static_cast<float>(s.position[i][a]));
            p.velocity.push_back(static_cast<float>(s.velocity[i][a]));
        }
        p.radius.push_back(static_cast<float>(s.radius[i]));
        p.mass.push_back(
            static_cast<float>(2500.0 * 4.0 / 3.0 * std::numbers::pi * std::pow(s.radius[i], 3)));
    }
    return p;
}

// E[|x|²] of the kernel's ball-truncated Gaussian, by Simpson's rule.
double kernel_second_moment(const GaussianKernel& k) {
    const int n = 4000;
    const double h = k.reach() / n;
    double num = 0.0, den = 0.0;
    for (int i = 0; i <= n; ++i) {
        const double r = i * h;
        const double w = (i == 0 || i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
        const double g = std::exp(-0.5 * r * r / (k.width * k.width)) * r * r;
        num += w * g * r * r;
        den += w * g;
    }
    return num / den;
}

template <typename Visit>
void for_each_active(const grid::VoxelGrid& g, Visit visit) {
    const auto& t = *g.topology;
    for (std::size_t n = 0; n < t.leaf_count(); ++n) {
        for (int o = 0; o < grid::kLeafVoxels; ++o) {
            if (!t.masks()[n].test(o))
                continue;
            const grid::Coord v{t.origins()[n][0] + (o >> 6), t.origins()[n][1] + ((o >> 3) & 7),
                                t.origins()[n][2] + (o & 7)};
            visit(v, n * grid::kLeafVoxels + static_cast<std::size_t>(o));
        }
    }
}

TEST(CoarseGrainKinematics, ARigidlyRotatingBedGivesOmegaCrossRAndOnlyItsKernelSpread) {
    const generate::RigidRotation bed({.particles = 0, .seed = 1});
    const auto p = from_state(bed.particles(0.37));
    const CoarseGrainSettings s{.voxel_size = 0.004,
                                .kernel = {.width = 0.004, .cutoff = 3.0},
                                .conserve = false,
                                .box = std::nullopt};
    const auto grids =
        coarse_grain(p.view(), parse_fields("solid_fraction,velocity,granular_temperature"), s);
    const double omega = generate::RigidRotation::kOmega;
    const double top_speed = omega * generate::RigidRotation::kCylinderRadius;
    const double margin = s.kernel.reach();
    // A linear field's fluctuation across the kernel: v′ = ω × (xᵢ − x), so
    // T = ω² E[dx² + dy²] / 3 = (2/9) ω² E[|d|²] for a full, uniform kernel.
    const double t_kernel = 2.0 / 9.0 * omega * omega * kernel_second_moment(s.kernel);
    double worst = 0.0, t_sum = 0.0, t_max = 0.0;
    int interior = 0;
    for_each_active(grids[0], [&](const grid::Coord& v, std::size_t at) {
        const glm::dvec3 x{v[0] * s.voxel_size, v[1] * s.voxel_size, v[2] * s.voxel_size};
        const double r = std::hypot(x.x, x.y);
        if (r > generate::RigidRotation::kCylinderRadius - margin || x.z < margin ||
            x.z > generate::RigidRotation::kCylinderHeight - margin) {
            return;
        }
        const auto want = generate::RigidRotation::velocity(x);
        const float* got = &grids[1].values[3 * at];
        const double err = std::hypot(got[0] - want.x, got[1] - want.y, got[2] - want.z);
        worst = std::max(worst, err);
        t_sum += grids[2].values[at];
        t_max = std::max(t_max, double{grids[2].values[at]});
        ++interior;
    });
    ASSERT_GT(interior, 1000);
    EXPECT_LT(worst, 0.01 * top_speed) << "worst |u − ω×r| inside the bed";
    EXPECT_LT(t_max, 2e-3 * top_speed * top_speed) << "granular temperature of a rigid body";
    EXPECT_LT(t_max, 2.0 * t_kernel) << "T beyond the kernel's own spread of ω × r";
    EXPECT_NEAR(t_sum / interior, t_kernel, 0.3 * t_kernel) << "mean T inside the bed";
}

TEST(CoarseGrainKinematics, PlaneShearGivesTheLinearProfile) {
    const generate::SimpleShear box({.particles = 0, .seed = 2});
    const auto p = from_state(box.particles(0.21));
    const CoarseGrainSettings s{.voxel_size = 0.004,
                                .kernel = {.width = 0.004, .cutoff = 3.0},
                                .conserve = false,
                                .box = std::nullopt};
    const auto grids = coarse_grain(p.view(), parse_fields("velocity"), s);
    const double margin = s.kernel.reach();
    const double top_speed =
        generate::SimpleShear::kShearRate * 0.5 * generate::SimpleShear::kHeight;
    double worst = 0.0;
    // Least-squares line u_x = a + b z through the interior voxels.
    double n = 0.0, sz = 0.0, su = 0.0, szz = 0.0, szu = 0.0;
    for_each_active(grids[0], [&](const grid::Coord& v, std::size_t at) {
        const glm::dvec3 x{v[0] * s.voxel_size, v[1] * s.voxel_size, v[2] * s.voxel_size};
        if (x.y < margin || x.y > generate::SimpleShear::kWidth - margin || x.z < margin ||
            x.z > generate::SimpleShear::kHeight - margin || x.x < margin ||
            x.x > generate::SimpleShear::kLength - margin) {
            return;
        }
        const auto want = generate::SimpleShear::velocity(x);
        const float* got = &grids[0].values[3 * at];
        worst = std::max(worst, std::hypot(got[0] - want.x, got[1] - want.y, got[2] - want.z));
        n += 1.0;
        sz += x.z;
        su += got[0];
        szz += x.z * x.z;
        szu += x.z * got[0];
    });
    ASSERT_GT(n, 1000.0);
    const double slope = (n * szu - sz * su) / (n * szz - sz * sz);
    const double intercept = (su - slope * sz) / n;
    const double rate = generate::SimpleShear::kShearRate;
    EXPECT_NEAR(slope, rate, 0.01 * rate) << "shear rate of the coarse-grained profile";
    EXPECT_NEAR(-intercept / slope, generate::SimpleShear::kRestHeight, 1e-3)
        << "height of the plane at rest";
    EXPECT_LT(worst, 0.02 * top_speed) << "worst |u − γ̇ (z − z₀) x̂| inside the box";
}

}  // namespace
}  // namespace granary::continuum
