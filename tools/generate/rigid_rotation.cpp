#include "tools/generate/rigid_rotation.h"

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "tools/generate/mesh_builder.h"
#include "tools/generate/random_packing.h"

namespace granary::generate {
namespace {

using std::numbers::pi;

constexpr std::int64_t kDefaultParticles = 12'000;
// Above this fill fraction pushing random centres apart stops converging in reasonable time;
// random close packing of these sizes lies near 0.64.
constexpr double kMaxFill = 0.58;
constexpr int kWallCellsAround = 96;
constexpr int kWallCellsUp = 4;
constexpr int kBaseCells = 16;

double cylinder_volume() {
    return pi * RigidRotation::kCylinderRadius * RigidRotation::kCylinderRadius *
           RigidRotation::kCylinderHeight;
}

// The mean sphere volume for radii uniform in [a, b]: (4/3) π (b⁴ − a⁴) / (4 (b − a)).
double mean_sphere_volume() {
    const double a = RigidRotation::kRadiusMin;
    const double b = RigidRotation::kRadiusMax;
    return 4.0 / 3.0 * pi * (b * b * b * b - a * a * a * a) / (4.0 * (b - a));
}

packing::Region cylinder_region() {
    constexpr double R = RigidRotation::kCylinderRadius;
    constexpr double H = RigidRotation::kCylinderHeight;
    packing::Region region;
    region.lo = {-R, -R, 0.0};
    region.hi = {R, R, H};
    region.contains = [](const glm::dvec3& p, double r) {
        return std::hypot(p.x, p.y) <= R - r && p.z >= r && p.z <= H - r;
    };
    region.confine = [](const glm::dvec3& p, double r) {
        glm::dvec3 c = p;
        const double rho = std::hypot(p.x, p.y);
        if (rho > R - r) {
            c.x *= (R - r) / rho;
            c.y *= (R - r) / rho;
        }
        c.z = std::clamp(p.z, r, H - r);
        return c;
    };
    return region;
}

// Shirley and Chiu's concentric map of the unit square onto the unit disc: a grid of quads over
// the disc without the collapsed cells of a polar grid at the centre.
glm::dvec3 disc_point(double u, double v) {
    const double a = 2.0 * u - 1.0;
    const double b = 2.0 * v - 1.0;
    if (a == 0.0 && b == 0.0) {
        return {0.0, 0.0, 0.0};
    }
    const bool wide = std::abs(a) > std::abs(b);
    const double r = wide ? a : b;
    const double phi = wide ? 0.25 * pi * b / a : 0.5 * pi - 0.25 * pi * a / b;
    return {r * std::cos(phi), r * std::sin(phi), 0.0};
}

}  // namespace

struct RigidRotation::Impl {
    packing::Packing bed;
};

RigidRotation::RigidRotation(const CaseParameters& parameters) {
    const std::int64_t n = parameters.particles == 0 ? kDefaultParticles : parameters.particles;
    const auto most =
        static_cast<std::int64_t>(kMaxFill * cylinder_volume() / mean_sphere_volume());
    if (n < 1 || n > most) {
        throw ValueError(fmt::format(
            "rigid-rotation: {} particles do not fit; the cylinder takes 1 to {} (fill {})", n,
            most, kMaxFill));
    }
    packing::Request request;
    request.count = n;
    request.radius_min = kRadiusMin;
    request.radius_max = kRadiusMax;
    request.seed = parameters.seed;
    auto impl = std::make_shared<Impl>();
    impl->bed = packing::pack(cylinder_region(), request);
    impl_ = std::move(impl);
}

std::string RigidRotation::description() const {
    return fmt::format("rigid rotation: {} spheres of 2-3 mm turning at {} rad/s in a cylinder",
                       impl_->bed.radius.size(), kOmega);
}

glm::dvec3 RigidRotation::angular_velocity() {
    return {0.0, 0.0, kOmega};
}

glm::dvec3 RigidRotation::velocity(const glm::dvec3& p) {
    return glm::cross(angular_velocity(), p);
}

glm::dvec3 RigidRotation::position(const glm::dvec3& p0, double t) {
    const double c = std::cos(kOmega * t);
    const double s = std::sin(kOmega * t);
    return {c * p0.x - s * p0.y, s * p0.x + c * p0.y, p0.z};
}

ParticleState RigidRotation::particles(double t) const {
    const packing::Packing& bed = impl_->bed;
    ParticleState s;
    s.reserve(bed.centre.size());
    for (std::size_t i = 0; i < bed.centre.size(); ++i) {
        const glm::dvec3 p = position(bed.centre[i], t);
        s.push_back(static_cast<std::int32_t>(i + 1), p, velocity(p), angular_velocity(),
                    bed.radius[i], bed.material[i]);
    }
    return s;
}

std::vector<Surface> RigidRotation::surfaces(double t) const {
    std::vector<Surface> out;
    out.push_back(quad_grid("wall", kWallCellsAround, kWallCellsUp, [t](double u, double v) {
        const double phi = 2.0 * pi * u;
        const glm::dvec3 p0{kCylinderRadius * std::cos(phi), kCylinderRadius * std::sin(phi),
                            v * kCylinderHeight};
        return position(p0, t);
    }));
    // v before u so that the base's quads face down, out of the cylinder.
    out.push_back(quad_grid("base", kBaseCells, kBaseCells, [t](double u, double v) {
        return position(kCylinderRadius * disc_point(v, u), t);
    }));
    return out;
}

double RigidRotation::max_relative_overlap() const {
    return impl_->bed.max_relative_overlap;
}

double RigidRotation::solid_fraction() const {
    return packing::solid_volume(impl_->bed) / cylinder_volume();
}

}  // namespace granary::generate
