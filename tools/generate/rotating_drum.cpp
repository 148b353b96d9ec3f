#include "tools/generate/rotating_drum.h"

#include <fmt/format.h>

#include <cmath>
#include <mutex>
#include <numbers>

#include "core/error.h"
#include "tools/generate/drum_fill.h"
#include "tools/generate/mesh_builder.h"
#include "tools/generate/soft_sphere_dem.h"

namespace granary::generate {
namespace {

constexpr double kGravity = 9.81;
constexpr std::int64_t kDefaultParticles = 5000;
constexpr std::int64_t kMinParticles = 200;
constexpr std::int64_t kMaxParticles = 200'000;
// R = 50 mm for the default count; R and L grow as n^(1/3), so every count gives the same shape.
constexpr double kDefaultRadius = 0.05;
// Ω = 3 rad/s at R = 50 mm: Froude number Ω²R/g = 0.046, the rolling-to-cascading regime; kept
// for every drum size so that the flow looks the same.
constexpr double kFroude = 3.0 * 3.0 * kDefaultRadius / kGravity;
constexpr double kFill = 0.35;            // share of the drum volume the settled bed takes
constexpr double kSettledPacking = 0.60;  // solid fraction assumed for that bed
constexpr double kDensity = 2500.0;       // glass
// k_n is softened so that the step is large (15 steps per contact of two 1 mm spheres is
// 22 µs) while overlaps stay near 1 % of a radius (a few % at the worst impacts).
constexpr double kStiffness = 500.0;
constexpr double kStepsPerContact = 15.0;

// Warm-up: the bed falls from its lattice, settles and is lifted by the wall until the angle of
// its centre of mass stops changing, which is when the avalanche has become steady.
constexpr double kWarmUpChunk = 0.05;
constexpr double kMinWarmUp = 0.3;
constexpr double kMaxWarmUp = 1.0;
constexpr double kSteadyAngle = 1.0 * std::numbers::pi / 180.0;  // change per chunk

// Surfaces.
constexpr int kCellsAround = 96;
constexpr int kCellsAlong = 8;
constexpr int kEndRings = 8;

dem::Settings settings_for(const drum::Bed& bed, std::int64_t n) {
    dem::Settings s;
    s.drum.radius = kDefaultRadius * std::cbrt(static_cast<double>(n) / kDefaultParticles);
    const double area = std::numbers::pi * s.drum.radius * s.drum.radius;
    s.drum.length = drum::solid_volume(bed) / (kSettledPacking * kFill * area);
    s.drum.angular_velocity = std::sqrt(kFroude * kGravity / s.drum.radius);
    // The rough cylinder lifts the bed; the end walls are smooth glass.
    s.drum.cylinder = {kStiffness, 0.5, 0.8};
    s.drum.ends = {kStiffness, 0.5, 0.3};
    s.spheres = {kStiffness, 0.5, 0.4};
    s.density = kDensity;
    s.gravity = kGravity;
    const double smallest = drum::kSizes[0].radius;
    const double mass = kDensity * 4.0 / 3.0 * std::numbers::pi * std::pow(smallest, 3);
    s.step = dem::contact_duration(s.spheres, 0.5 * mass) / kStepsPerContact;
    s.skin = 0.4 * smallest;
    return s;
}

// Angle of the centre of mass from straight below the axis, positive towards −x (the side the
// wall lifts the bed on, as Ω turns the bottom towards −x).
double centre_of_mass_angle(const dem::Spheres& s) {
    glm::dvec3 sum{0.0};
    double total = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const double m = std::pow(s.radius[i], 3);
        sum += m * s.position[i];
        total += m;
    }
    const glm::dvec3 c = sum / total;
    return std::atan2(-c.x, -c.z);
}

// Runs until the bed angle is steady; returns the simulated time.
double warm_up(dem::SoftSphereDem& run) {
    const auto chunk = static_cast<std::int64_t>(std::llround(kWarmUpChunk / run.settings().step));
    const double chunk_time = static_cast<double>(chunk) * run.settings().step;
    double elapsed = 0.0;
    double angle = centre_of_mass_angle(run.spheres());
    while (elapsed < kMaxWarmUp) {
        run.run(chunk);
        elapsed += chunk_time;
        const double next = centre_of_mass_angle(run.spheres());
        const bool steady = std::abs(next - angle) < kSteadyAngle;
        angle = next;
        if (elapsed >= kMinWarmUp && steady) {
            break;
        }
    }
    return elapsed;
}

dem::Spheres starting_bed(const drum::Bed& bed, const dem::Settings& s, std::uint64_t seed) {
    dem::Spheres spheres;
    spheres.position = drum::lattice_fill(bed, s.drum.radius, s.drum.length, seed);
    spheres.radius = bed.radius;
    spheres.angular_velocity.assign(bed.radius.size(), glm::dvec3{0.0});
    // Turning with the drum from the start, so that the wall need not spin the bed up.
    const double omega = s.drum.angular_velocity;
    for (const auto& p : spheres.position) {
        spheres.velocity.push_back({omega * p.z, 0.0, -omega * p.x});
    }
    return spheres;
}

// A point turned by angle a about +y.
glm::dvec3 turned(const glm::dvec3& p, double a) {
    const double c = std::cos(a);
    const double s = std::sin(a);
    return {c * p.x + s * p.z, p.y, -s * p.x + c * p.z};
}

// A disc of tria3 at y, a fan at the centre and quads split in two further out. `facing` is
// the sign of the y component of the normals.
void add_disc(Surface& out, double radius, double y, double facing, double angle) {
    const auto base = static_cast<std::int32_t>(out.nodes.size());
    out.nodes.push_back({0.0, y, 0.0});
    for (int ring = 1; ring <= kEndRings; ++ring) {
        for (int k = 0; k < kCellsAround; ++k) {
            const double a = 2.0 * std::numbers::pi * k / kCellsAround;
            const double rho = radius * ring / kEndRings;
            out.nodes.push_back(turned({rho * std::cos(a), y, rho * std::sin(a)}, angle));
        }
    }
    const auto node = [&](int ring, int k) {
        return ring == 0 ? base : base + 1 + (ring - 1) * kCellsAround + (k % kCellsAround);
    };
    // Listed outwards, then in growing angle, a triangle faces −y; the +y disc reverses it.
    const auto triangle = [&](std::int32_t a, std::int32_t b, std::int32_t c) {
        if (facing < 0.0) {
            out.connectivity.insert(out.connectivity.end(), {a, b, c});
        } else {
            out.connectivity.insert(out.connectivity.end(), {a, c, b});
        }
    };
    for (int ring = 0; ring < kEndRings; ++ring) {
        for (int k = 0; k < kCellsAround; ++k) {
            if (ring == 0) {
                triangle(node(0, 0), node(1, k), node(1, k + 1));
                continue;
            }
            triangle(node(ring, k), node(ring + 1, k), node(ring + 1, k + 1));
            triangle(node(ring, k), node(ring + 1, k + 1), node(ring, k + 1));
        }
    }
}

}  // namespace

struct RotatingDrum::Impl {
    dem::Settings settings;
    std::vector<std::int32_t> material;
    double warm_up_time = 0.0;
    double bed_angle = 0.0;
    std::unique_ptr<const dem::SoftSphereDem> start;  // t = 0, after the warm-up
    // The run continued from `start`, `cached_steps` steps on; particles(t) moves it forward
    // under the lock and takes a copy for the last, partial step.
    mutable std::mutex mutex;
    mutable std::unique_ptr<dem::SoftSphereDem> cached;
};

RotatingDrum::RotatingDrum(const CaseParameters& parameters) : impl_(std::make_unique<Impl>()) {
    const std::int64_t n = parameters.particles == 0 ? kDefaultParticles : parameters.particles;
    if (n < kMinParticles || n > kMaxParticles) {
        throw ValueError(fmt::format("rotating-drum: use {} to {} particles, not {}", kMinParticles,
                                     kMaxParticles, n));
    }
    const auto bed = drum::draw_bed(n, parameters.seed);
    impl_->settings = settings_for(bed, n);
    impl_->material = bed.material;
    auto run = std::make_unique<dem::SoftSphereDem>(
        impl_->settings, starting_bed(bed, impl_->settings, parameters.seed));
    impl_->warm_up_time = warm_up(*run);
    impl_->bed_angle = centre_of_mass_angle(run->spheres());
    impl_->cached = std::make_unique<dem::SoftSphereDem>(*run);
    impl_->start = std::move(run);
}

RotatingDrum::~RotatingDrum() = default;
RotatingDrum::RotatingDrum(RotatingDrum&&) noexcept = default;
RotatingDrum& RotatingDrum::operator=(RotatingDrum&&) noexcept = default;

std::string RotatingDrum::description() const {
    const auto& d = impl_->settings.drum;
    return fmt::format("rotating drum: {} spheres 1-2 mm, R {:.0f} mm, L {:.0f} mm, {:.2f} rad/s",
                       impl_->material.size(), d.radius * 1e3, d.length * 1e3, d.angular_velocity);
}

ParticleState RotatingDrum::particles(double t) const {
    if (!std::isfinite(t) || t < 0.0) {
        throw ValueError(fmt::format(
            "rotating-drum: the run starts at t = 0 after its warm-up; t = {} is outside", t));
    }
    const double h = impl_->settings.step;
    const auto steps = static_cast<std::int64_t>(std::floor(t / h));
    const double rest = std::max(t - static_cast<double>(steps) * h, 0.0);
    std::unique_ptr<dem::SoftSphereDem> at;
    {
        const std::lock_guard lock(impl_->mutex);
        auto& cached = impl_->cached;
        if (cached->steps() > impl_->start->steps() + steps) {
            cached = std::make_unique<dem::SoftSphereDem>(*impl_->start);
        }
        cached->run(impl_->start->steps() + steps - cached->steps());
        at = std::make_unique<dem::SoftSphereDem>(*cached);
    }
    if (rest > 0.0) {
        at->step(rest);
    }
    const auto& s = at->spheres();
    ParticleState out;
    out.reserve(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        out.push_back(static_cast<std::int32_t>(i + 1), s.position[i], s.velocity[i],
                      s.angular_velocity[i], s.radius[i], impl_->material[i]);
    }
    return out;
}

std::vector<Surface> RotatingDrum::surfaces(double t) const {
    const auto& d = impl_->settings.drum;
    const double angle = d.angular_velocity * t;
    // u along the axis, v around it: the quads' normals then point out of the drum.
    Surface wall = quad_grid("drum", kCellsAlong, kCellsAround, [&](double u, double v) {
        const double a = 2.0 * std::numbers::pi * v;
        return turned({d.radius * std::cos(a), d.length * u, d.radius * std::sin(a)}, angle);
    });
    Surface ends{"end walls", ensight::ElementType::tria3, {}, {}};
    add_disc(ends, d.radius, 0.0, -1.0, angle);
    add_disc(ends, d.radius, d.length, 1.0, angle);
    std::vector<Surface> out;
    out.push_back(std::move(wall));
    out.push_back(std::move(ends));
    return out;
}

double RotatingDrum::drum_radius() const {
    return impl_->settings.drum.radius;
}
double RotatingDrum::drum_length() const {
    return impl_->settings.drum.length;
}
double RotatingDrum::angular_velocity() const {
    return impl_->settings.drum.angular_velocity;
}
double RotatingDrum::dem_step() const {
    return impl_->settings.step;
}
double RotatingDrum::contact_duration() const {
    return impl_->settings.step * kStepsPerContact;
}
double RotatingDrum::warm_up_time() const {
    return impl_->warm_up_time;
}
double RotatingDrum::bed_angle() const {
    return impl_->bed_angle;
}

}  // namespace granary::generate
