#include "tools/generate/spouted_bed.h"

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "tools/generate/mesh_builder.h"
#include "tools/generate/random.h"

namespace granary::generate {
namespace {

constexpr double kGravity = 9.81;

// Chamber (docs/cases/spouted-bed.md): x across, y through the slot, z up.
constexpr double kHalfWidth = 0.152 / 2.0;
constexpr double kDepth = 0.015;
constexpr double kHeight = 0.4;
constexpr double kNozzleHalfWidth = 0.0095;
constexpr double kConeTop = kHalfWidth - kNozzleHalfWidth;  // 45° hopper: w(z) = b + z below

// Particles and their lanes.
constexpr double kDiameter = 0.003;
constexpr double kRadius = kDiameter / 2.0;
constexpr int kLanesPerSide = 20;  // (W/2 − b − 2r) / M = 3.175 mm ≥ 1.05 d
constexpr int kLayers = 4;         // (D − 2r) / (K − 1) = 4 mm ≥ 1.05 d
constexpr int kLanes = 2 * kLanesPerSide * kLayers;
constexpr double kLayerSpacing = (kDepth - 2.0 * kRadius) / (kLayers - 1);
constexpr double kGap = 1.05 * kDiameter;
constexpr double kSpoutHalfWidth = kNozzleHalfWidth;
constexpr double kSpoutFill = 0.8;  // spout lanes use the central 80 % of the spout
// The annulus ends where its lanes span only 0.2 r. A sphere touching a 45° wall has its centre
// √2 r from the wall along x, so this is the lowest height at which the lanes still fit.
constexpr double kBedBottom = (1.0 + std::numbers::sqrt2 + 0.2) * kRadius;

// Loop stages.
constexpr double kAnnulusSpeed = 0.025;
constexpr double kSpoutSpeed = 1.2;
constexpr double kEntrainmentTime = 0.03;
constexpr double kFountainTime = 2.0 * kSpoutSpeed / kGravity;
constexpr double kSlotTime = kGap / kAnnulusSpeed;  // successive particles of one lane
// Time a lane needs per metre of bed depth: down the annulus and back up the spout.
constexpr double kTimePerDepth = 1.0 / kAnnulusSpeed + 1.0 / kSpoutSpeed;
constexpr double kMinBedDepth = 5.0 * kDiameter;
constexpr double kMaxBedTop = 0.6 * kHeight;
constexpr double kGoldenFraction = 0.6180339887498949;  // spreads lane phases evenly

constexpr std::int64_t kDefaultParticles = 5000;
constexpr double kTracerFraction = 0.05;
constexpr double kMaxSpin = 50.0;

// Gas jet.
constexpr double kJetWidth = kNozzleHalfWidth;  // σ0
constexpr double kJetSpread = 0.1;              // dσ/dz
constexpr double kNozzleSpeed = 20.0;
constexpr double kPulseAmplitude = 0.1;
constexpr double kPulseFrequency = 5.0;
// u_z(0, 0) = Q0 / (√π σ0), so this Q0 gives the nozzle speed on the centreline.
const double kFlowRate = kNozzleSpeed * std::sqrt(std::numbers::pi) * kJetWidth;

// Fluid mesh.
constexpr int kCellsX = 16;
constexpr int kCellsY = 2;
constexpr int kCellsCone = 10;
constexpr int kCellsColumn = 50;

// Chamber half-width at height z; below the nozzle plane the slot continues straight down.
double half_width(double z) {
    return z < kConeTop ? kNozzleHalfWidth + std::max(z, 0.0) : kHalfWidth;
}

// Height of node row k of the structured meshes: rows 0..kCellsCone span the hopper, so the
// hopper corner is a row and every cell has flat faces.
double row_height(int k) {
    if (k <= kCellsCone) {
        return kConeTop * k / kCellsCone;
    }
    return kConeTop + (kHeight - kConeTop) * (k - kCellsCone) / kCellsColumn;
}

double row_height_at(double s, int rows) {
    return row_height(static_cast<int>(std::lround(s * rows)));
}

// Width of the lane fan at height z: lane q sits q·fan(z) out from the spout edge. The fan is
// the full annulus in the column and shrinks linearly in the hopper to 0.2 r at the bed bottom,
// slightly faster than the wall, so that the outermost lane (q = 0.975) keeps √2 r from it.
constexpr double kColumnFan = kHalfWidth - kSpoutHalfWidth - 2.0 * kRadius;
constexpr double kBottomFan = 0.2 * kRadius;
constexpr double kFanSlope = (kColumnFan - kBottomFan) / (kConeTop - kBedBottom);

double fan(double z) {
    return z < kConeTop ? kBottomFan + kFanSlope * (z - kBedBottom) : kColumnFan;
}
double fan_slope(double z) {
    return z < kConeTop ? kFanSlope : 0.0;
}

double bed_depth_for(double period) {
    return (period - kEntrainmentTime - kFountainTime) / kTimePerDepth;
}

double distance_to_segment(double x, double z, double x0, double z0, double x1, double z1) {
    const double dx = x1 - x0;
    const double dz = z1 - z0;
    const double s = std::clamp(((x - x0) * dx + (z - z0) * dz) / (dx * dx + dz * dz), 0.0, 1.0);
    return std::hypot(x - (x0 + s * dx), z - (z0 + s * dz));
}

double flow_rate(double t) {
    return kFlowRate *
           (1.0 + kPulseAmplitude * std::sin(2.0 * std::numbers::pi * kPulseFrequency * t));
}

// Below the nozzle plane the jet keeps its nozzle width, so the flow there is straight.
double jet_width(double z) {
    return kJetWidth + kJetSpread * std::max(z, 0.0);
}
double jet_width_slope(double z) {
    return z > 0.0 ? kJetSpread : 0.0;
}

}  // namespace

struct SpoutedBed::Impl {
    /// What stays fixed for one particle along its loop.
    struct Track {
        double side = 1.0;    // σ = ±1
        double q = 0.5;       // lane position across the annulus, in (0, 1)
        double y = 0.0;       // depth layer
        double offset = 0.0;  // loop time at t = 0
        double spin = 0.0;    // fountain angular velocity about y
        double x_spout = 0.0;
        double x_land = 0.0;
        double x_low = 0.0;   // x where the annulus ends
        double vx_low = 0.0;  // and the x velocity there
        std::int32_t material = 1;
    };
    struct Motion {
        glm::dvec3 position;
        glm::dvec3 velocity;
        Stage stage;
    };

    std::int64_t count = 0;
    double period = 0.0;
    double bed_top = 0.0;
    double descent_time = 0.0;
    double spout_time = 0.0;
    std::vector<Track> tracks;  // one per particle, in id order

    [[nodiscard]] double lane_x(const Track& a, double z) const {
        return a.side * (kSpoutHalfWidth + kRadius + a.q * fan(z));
    }

    [[nodiscard]] Motion motion(const Track& a, double t) const {
        // floor rather than fmod: exact to rounding and several times faster.
        const double loop = t + a.offset;
        double u = loop - period * std::floor(loop / period);
        if (u >= period || u < 0.0) {
            u = 0.0;
        }
        if (u < descent_time) {
            const double z = bed_top - kAnnulusSpeed * u;
            const double vx = -a.side * a.q * fan_slope(z) * kAnnulusSpeed;
            return {{lane_x(a, z), a.y, z}, {vx, 0.0, -kAnnulusSpeed}, Stage::annulus};
        }
        u -= descent_time;
        if (u < kEntrainmentTime) {
            // Cubic Hermite: leaves the annulus with its velocity and ends at the spout base with
            // zero velocity; z dips by 4/27 u_a T_e (0.1 mm) and comes back. The jet then takes
            // the particle up at U_s at once, the one kink besides the fountain landing.
            const double s = u / kEntrainmentTime;
            const double h00 = (2.0 * s - 3.0) * s * s + 1.0;
            const double h10 = ((s - 2.0) * s + 1.0) * s;
            const double h01 = (3.0 - 2.0 * s) * s * s;
            const double d00 = (6.0 * s - 6.0) * s;
            const double d10 = (3.0 * s - 4.0) * s + 1.0;
            const double d01 = -d00;
            const double m0 = a.vx_low * kEntrainmentTime;
            const double x = a.x_low * h00 + m0 * h10 + a.x_spout * h01;
            const double vx = (a.x_low * d00 + m0 * d10 + a.x_spout * d01) / kEntrainmentTime;
            const double z = kBedBottom - kAnnulusSpeed * kEntrainmentTime * h10;
            return {{x, a.y, z}, {vx, 0.0, -kAnnulusSpeed * d10}, Stage::entrainment};
        }
        u -= kEntrainmentTime;
        if (u < spout_time) {
            return {{a.x_spout, a.y, kBedBottom + kSpoutSpeed * u},
                    {0.0, 0.0, kSpoutSpeed},
                    Stage::spout};
        }
        u -= spout_time;
        const double vx = (a.x_land - a.x_spout) / kFountainTime;
        return {{a.x_spout + vx * u, a.y, bed_top + (kSpoutSpeed - 0.5 * kGravity * u) * u},
                {vx, 0.0, kSpoutSpeed - kGravity * u},
                Stage::fountain};
    }
};

SpoutedBed::SpoutedBed(const CaseParameters& parameters) {
    auto impl = std::make_shared<Impl>();
    const std::int64_t n = parameters.particles == 0 ? kDefaultParticles : parameters.particles;
    if (n < 0) {
        throw ValueError(
            fmt::format("spouted-bed: the particle count must be positive, not {}", n));
    }

    // Each lane carries a whole number of particles, one slot time apart, so the loop period
    // and with it the bed depth follow from the fullest lane.
    const auto slots_needed = [](double depth) {
        return (depth * kTimePerDepth + kEntrainmentTime + kFountainTime) / kSlotTime;
    };
    const auto min_slots = static_cast<std::int64_t>(std::ceil(slots_needed(kMinBedDepth)));
    const auto max_slots =
        static_cast<std::int64_t>(std::floor(slots_needed(kMaxBedTop - kBedBottom)));
    const std::int64_t min_particles = (min_slots - 1) * kLanes + 1;
    const std::int64_t max_particles = max_slots * kLanes;
    if (n < min_particles || n > max_particles) {
        throw ValueError(fmt::format(
            "spouted-bed: {} particles would make the bed {}; use {} to {} particles", n,
            n < min_particles ? "shallower than 15 mm" : "rise above 0.6 of the 0.4 m column",
            min_particles, max_particles));
    }
    impl->count = n;
    const std::int64_t base = n / kLanes;
    const std::int64_t extra = n % kLanes;
    const std::int64_t slots = base + (extra > 0 ? 1 : 0);
    impl->period = static_cast<double>(slots) * kSlotTime;
    const double depth = bed_depth_for(impl->period);
    impl->bed_top = kBedBottom + depth;
    impl->descent_time = depth / kAnnulusSpeed;
    impl->spout_time = depth / kSpoutSpeed;

    Random phases(mix_seed(parameters.seed, 1));
    const double time_shift = phases.uniform(0.0, impl->period);
    impl->tracks.reserve(static_cast<std::size_t>(n));
    for (int k = 0; k < kLayers; ++k) {
        const double layer_phase = phases.uniform();
        for (int side_index = 0; side_index < 2; ++side_index) {
            const double side = side_index == 0 ? -1.0 : 1.0;
            for (int m = 0; m < kLanesPerSide; ++m) {
                const int lane = (2 * k + side_index) * kLanesPerSide + m;
                // Lanes are numbered across the spout, left to right. Spout lanes closer than d
                // in x are at most 7 apart, and golden-ratio phases keep those at least 0.09 slot
                // times (13 mm of spout) apart, so the spout itself is free of overlaps.
                const int across = side_index == 0 ? kLanesPerSide - 1 - m : kLanesPerSide + m;
                const double phase = across * kGoldenFraction + layer_phase;
                Impl::Track a;
                a.side = side;
                a.q = (m + 0.5) / kLanesPerSide;
                a.y = kRadius + kLayerSpacing * k;
                a.x_spout = side * kSpoutFill * a.q * kSpoutHalfWidth;
                a.x_land = impl->lane_x(a, impl->bed_top);
                a.x_low = impl->lane_x(a, kBedBottom);
                a.vx_low = -side * a.q * fan_slope(kBedBottom) * kAnnulusSpeed;
                // The remainder goes to evenly spread lanes, one extra particle each.
                const std::int64_t in_lane =
                    base + (lane + 1) * extra / kLanes - lane * extra / kLanes;
                for (std::int64_t j = 0; j < in_lane; ++j) {
                    const double offset = time_shift + (phase - std::floor(phase)) * kSlotTime +
                                          static_cast<double>(j) * kSlotTime;
                    a.offset = std::fmod(offset, impl->period);
                    impl->tracks.push_back(a);
                }
            }
        }
    }

    Random spins(mix_seed(parameters.seed, 2));
    for (auto& a : impl->tracks) {
        a.spin = spins.uniform(-kMaxSpin, kMaxSpin);
    }
    // Exactly 5 % tracers, drawn by a partial Fisher–Yates shuffle.
    Random tracers(mix_seed(parameters.seed, 3));
    std::vector<std::size_t> order(impl->tracks.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
        order[i] = i;
    }
    const auto tracer_count =
        static_cast<std::size_t>(std::llround(kTracerFraction * static_cast<double>(n)));
    for (std::size_t i = 0; i < tracer_count; ++i) {
        const std::size_t j = i + tracers.below(order.size() - i);
        std::swap(order[i], order[j]);
        impl->tracks[order[i]].material = 2;
    }
    impl_ = std::move(impl);
}

std::string SpoutedBed::description() const {
    return fmt::format("spouted bed: {} beads of 3 mm, 19 mm nozzle, bed {:.0f} mm, spout 1.2 m/s",
                       impl_->count, impl_->bed_top * 1000.0);
}

ParticleState SpoutedBed::particles(double t) const {
    // Sized once and filled in place: push_back per particle costs as much as the motion.
    const std::size_t n = impl_->tracks.size();
    ParticleState s;
    s.id.resize(n);
    s.position.resize(n);
    s.velocity.resize(n);
    s.angular_velocity.resize(n);
    s.radius.assign(n, kRadius);
    s.material.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const auto& a = impl_->tracks[i];
        const auto m = impl_->motion(a, t);
        s.id[i] = static_cast<std::int32_t>(i + 1);
        s.position[i] = m.position;
        s.velocity[i] = m.velocity;
        s.angular_velocity[i] = {0.0, m.stage == Stage::fountain ? a.spin : 0.0, 0.0};
        s.material[i] = a.material;
    }
    return s;
}

std::vector<SpoutedBed::Stage> SpoutedBed::stages(double t) const {
    std::vector<Stage> out;
    out.reserve(impl_->tracks.size());
    for (const auto& a : impl_->tracks) {
        out.push_back(impl_->motion(a, t).stage);
    }
    return out;
}

std::vector<Surface> SpoutedBed::surfaces(double /*t*/) const {
    constexpr int rows = kCellsCone + kCellsColumn;
    // Every map below is oriented so that the quad normals point out of the chamber.
    Surface walls = quad_grid("walls", kCellsY, kCellsCone, [](double u, double v) {
        const double z = row_height_at(v, kCellsCone);
        return glm::dvec3{half_width(z), kDepth * u, z};
    });
    append(walls, quad_grid("left hopper", kCellsCone, kCellsY, [](double u, double v) {
               const double z = row_height_at(u, kCellsCone);
               return glm::dvec3{-half_width(z), kDepth * v, z};
           }));
    append(walls, quad_grid("right wall", kCellsY, kCellsColumn, [](double u, double v) {
               return glm::dvec3{
                   kHalfWidth, kDepth * u,
                   row_height(kCellsCone + static_cast<int>(std::lround(v * kCellsColumn)))};
           }));
    append(walls, quad_grid("left wall", kCellsColumn, kCellsY, [](double u, double v) {
               return glm::dvec3{
                   -kHalfWidth, kDepth * v,
                   row_height(kCellsCone + static_cast<int>(std::lround(u * kCellsColumn)))};
           }));
    append(walls, quad_grid("front", kCellsX, rows, [](double u, double v) {
               const double z = row_height_at(v, rows);
               return glm::dvec3{(2.0 * u - 1.0) * half_width(z), 0.0, z};
           }));
    append(walls, quad_grid("back", rows, kCellsX, [](double u, double v) {
               const double z = row_height_at(u, rows);
               return glm::dvec3{(2.0 * v - 1.0) * half_width(z), kDepth, z};
           }));
    Surface fluid = hexa_grid("fluid", kCellsX, kCellsY, rows, [](double u, double v, double w) {
        const double z = row_height_at(w, rows);
        return glm::dvec3{(2.0 * u - 1.0) * half_width(z), kDepth * v, z};
    });
    std::vector<Surface> out;
    out.push_back(std::move(walls));
    out.push_back(std::move(fluid));
    return out;
}

std::vector<NodeVectorField> SpoutedBed::node_fields(double t,
                                                     const std::vector<Surface>& surfaces) const {
    NodeVectorField field{"gas_velocity", {}};
    field.values.reserve(surfaces.size());
    for (const auto& s : surfaces) {
        auto& values = field.values.emplace_back();
        values.reserve(s.nodes.size());
        for (const auto& p : s.nodes) {
            values.push_back(gas_velocity(p, t));
        }
    }
    return {std::move(field)};
}

double SpoutedBed::gas_streamfunction(const glm::dvec3& p, double t) const {
    return 0.5 * flow_rate(t) * std::erf(p.x / jet_width(p.z));
}

glm::dvec3 SpoutedBed::gas_velocity(const glm::dvec3& p, double t) const {
    // ψ = Q/2 erf(η), η = x/σ(z): ∂ψ/∂x = Q e^(−η²) / (√π σ) and
    // ∂ψ/∂z = −∂ψ/∂x · η σ'(z), so the flow spreads as the jet widens.
    const double width = jet_width(p.z);
    const double eta = p.x / width;
    const double uz = flow_rate(t) * std::exp(-eta * eta) / (std::sqrt(std::numbers::pi) * width);
    return {uz * eta * jet_width_slope(p.z), 0.0, uz};
}

bool SpoutedBed::inside_chamber(const glm::dvec3& p, double r) const {
    // Rounding slack, so that nodes built on the walls count as inside.
    constexpr double kSlack = 1e-12;
    if (p.y < r - kSlack || p.y > kDepth - r + kSlack || p.z > kHeight - r + kSlack) {
        return false;
    }
    const double x = std::abs(p.x);
    if (x > half_width(p.z) + kSlack) {
        return false;
    }
    // The wall profile on the +x side: nozzle slot (open below), hopper, column (open above).
    const double far = 2.0 * kHeight;
    const double wall =
        std::min({distance_to_segment(x, p.z, kNozzleHalfWidth, -far, kNozzleHalfWidth, 0.0),
                  distance_to_segment(x, p.z, kNozzleHalfWidth, 0.0, kHalfWidth, kConeTop),
                  distance_to_segment(x, p.z, kHalfWidth, kConeTop, kHalfWidth, far)});
    return wall >= r - kSlack;
}

double SpoutedBed::period() const {
    return impl_->period;
}
double SpoutedBed::bed_height() const {
    return impl_->bed_top;
}
double SpoutedBed::bed_bottom() const {
    return kBedBottom;
}
double SpoutedBed::spout_speed() const {
    return kSpoutSpeed;
}
double SpoutedBed::annulus_speed() const {
    return kAnnulusSpeed;
}

}  // namespace granary::generate
