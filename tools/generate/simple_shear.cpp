#include "tools/generate/simple_shear.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "tools/generate/mesh_builder.h"
#include "tools/generate/random_packing.h"

namespace granary::generate {
namespace {

constexpr std::int64_t kDefaultParticles = 3'900;
// As for rigid-rotation: pushing random centres apart stops converging near this fill.
constexpr double kMaxFill = 0.58;
constexpr int kPlateCellsX = 20;
constexpr int kPlateCellsY = 10;

constexpr double box_volume() {
    return SimpleShear::kLength * SimpleShear::kWidth * SimpleShear::kHeight;
}

// The mean sphere volume for radii uniform in [a, b]: (4/3) π (b⁴ − a⁴) / (4 (b − a)).
double mean_sphere_volume() {
    const double a = SimpleShear::kRadiusMin;
    const double b = SimpleShear::kRadiusMax;
    return 4.0 / 3.0 * std::numbers::pi * (b * b * b * b - a * a * a * a) / (4.0 * (b - a));
}

// Walls at y = 0, y = W (the sides of a shear cell) and the plates at z = 0, z = H; x periodic.
packing::Region box_region() {
    constexpr double W = SimpleShear::kWidth;
    constexpr double H = SimpleShear::kHeight;
    packing::Region region;
    region.lo = {0.0, 0.0, 0.0};
    region.hi = {SimpleShear::kLength, W, H};
    region.periodic_x = true;
    region.contains = [](const glm::dvec3& p, double r) {
        return p.y >= r && p.y <= W - r && p.z >= r && p.z <= H - r;
    };
    region.confine = [](const glm::dvec3& p, double r) {
        return glm::dvec3{p.x, std::clamp(p.y, r, W - r), std::clamp(p.z, r, H - r)};
    };
    return region;
}

}  // namespace

struct SimpleShear::Impl {
    packing::Packing bed;
};

SimpleShear::SimpleShear(const CaseParameters& parameters) {
    const std::int64_t n = parameters.particles == 0 ? kDefaultParticles : parameters.particles;
    const auto most = static_cast<std::int64_t>(kMaxFill * box_volume() / mean_sphere_volume());
    if (n < 1 || n > most) {
        throw ValueError(
            fmt::format("simple-shear: {} particles do not fit; the box takes 1 to {} (fill {})", n,
                        most, kMaxFill));
    }
    packing::Request request;
    request.count = n;
    request.radius_min = kRadiusMin;
    request.radius_max = kRadiusMax;
    request.seed = parameters.seed;
    auto impl = std::make_shared<Impl>();
    impl->bed = packing::pack(box_region(), request);
    impl_ = std::move(impl);
}

std::string SimpleShear::description() const {
    return fmt::format("plane Couette shear: {} spheres of 2-3 mm, shear rate {} 1/s, x periodic",
                       impl_->bed.radius.size(), kShearRate);
}

glm::dvec3 SimpleShear::velocity(const glm::dvec3& p) {
    return {kShearRate * (p.z - kRestHeight), 0.0, 0.0};
}

glm::dvec3 SimpleShear::angular_velocity() {
    return {0.0, 0.5 * kShearRate, 0.0};
}

glm::dvec3 SimpleShear::position(const glm::dvec3& p0, double t) {
    const double x = std::fmod(p0.x + velocity(p0).x * t, kLength);
    // fmod keeps the sign of its argument; a result that rounds up to kLength wraps to 0.
    double wrapped = x < 0.0 ? x + kLength : x;
    wrapped = wrapped >= kLength ? 0.0 : wrapped;
    return {wrapped, p0.y, p0.z};
}

ParticleState SimpleShear::particles(double t) const {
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

std::vector<Surface> SimpleShear::surfaces(double /*t*/) const {
    std::vector<Surface> out;
    // u along y then x for the bottom so that its quads face −z; the top faces +z.
    out.push_back(quad_grid("bottom", kPlateCellsY, kPlateCellsX, [](double u, double v) {
        return glm::dvec3{v * kLength, u * kWidth, 0.0};
    }));
    out.push_back(quad_grid("top", kPlateCellsX, kPlateCellsY, [](double u, double v) {
        return glm::dvec3{u * kLength, v * kWidth, kHeight};
    }));
    return out;
}

double SimpleShear::max_relative_overlap() const {
    return impl_->bed.max_relative_overlap;
}

double SimpleShear::solid_fraction() const {
    return packing::solid_volume(impl_->bed) / box_volume();
}

}  // namespace granary::generate
