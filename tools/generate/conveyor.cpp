#include "tools/generate/conveyor.h"

#include <fmt/format.h>
#include <glm/vec2.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/error.h"
#include "tools/generate/mesh_builder.h"
#include "tools/generate/random.h"

namespace granary::generate {
namespace {

using std::numbers::pi;

// The moving bed: particles sit in slots (row, layer, lane) one pitch apart along the path,
// across it and vertically, so two particles can only meet if their slots' boxes do.
constexpr double kPitch = 0.033;  // the largest diameter plus 3 mm
constexpr double kBeltSpeed = 2.5;
constexpr double kGravity = 9.81;
constexpr double kRowPeriod = kPitch / kBeltSpeed;
constexpr int kLayers = 5;
constexpr int kLanes = 13;  // lanes of the bottom layer; layer k uses the middle 13 - 2k
constexpr int kMiddleLane = kLanes / 2;  // on the belt's centre line
constexpr int kSlotsPerRow = 45;
constexpr double kRadiusMin = 0.0075;
constexpr double kRadiusMax = 0.015;
// Jitter keeps each sphere this far inside its slot's box, which pays for the tilt of the boxes
// where the path curves (see docs/cases/conveyor.md).
constexpr double kMargin = 0.15e-3;
// The lateral jitter is capped because on the turn, where neighbouring boxes are tilted against
// each other, it brings a sphere closer to the next one in its lane by up to the jitter times
// that tilt.
constexpr double kLateralJitterMax = 1.5e-3;
constexpr double kOreFraction = 0.7;

// The station. The upper belt runs along +x from the hopper outlet at x = 0; the lower belt runs
// along +y, one metre lower.
constexpr double kUpperZ = 1.0;
constexpr double kLowerZ = 0.0;
constexpr double kHopperDrop = 0.3;
constexpr double kHeadX = 9.5;
constexpr double kTurnX = kHeadX + 0.1;
constexpr double kTurnY = 0.5;
constexpr double kUpperTailX = -0.4;
constexpr double kLowerTailY = 0.0;
constexpr double kLowerEndY = 10.0;
constexpr double kBeltWidth = 0.45;
constexpr double kSpoonTime = 0.2;  // the spoon brakes the fall to rest over this interval
constexpr double kHoodGap = 0.004;  // between the outermost sphere and the hood

constexpr std::int64_t kDefaultParticles = 25'000;
// Ids stay below 10^8 so that they fit the 8 columns of an ASCII EnSight measured file.
constexpr std::int64_t kMaxId = 99'999'999;
constexpr std::int64_t kMaxRowOffset = (kMaxId - kSlotsPerRow) / kSlotsPerRow;

double unit(std::uint64_t bits) {
    return static_cast<double>(bits >> 11) * 0x1.0p-53;
}

double row_time(std::int64_t j) {
    return static_cast<double>(j) * kRowPeriod;
}

struct Lane {
    double y = 0.0;       // lateral position on the upper belt
    double radius = 0.0;  // radius of its arc in the hood turn
    double life = 0.0;    // age at which its slots pass the end of the lower belt
};

struct SlotPlace {
    int layer = 0;
    int lane = 0;
};

// What a slot holds; every value is a pure function of (seed, row, slot).
struct SlotDraw {
    bool occupied = false;
    double radius = 0.0;
    double along = 0.0;     // jitter along the path
    double lateral = 0.0;   // jitter to the left of the path
    double vertical = 0.0;  // jitter up (zero for the bottom layer, which rests on the belt)
    std::int32_t material = 1;
};

// A point of a lane's horizontal path with its heading frame.
struct PathPoint {
    glm::dvec2 p{0.0};
    glm::dvec2 tangent{1.0, 0.0};
    glm::dvec2 normal{0.0, 1.0};  // to the left, towards the turn centre
    double turn_rate = 0.0;       // d(heading)/dt
};

struct Fall {
    double z = 0.0;  // height of the bed's bottom
    double w = 0.0;  // its vertical velocity
};

// The vertical motion common to every slot, as a function of age.
struct Profile {
    double drop_time = 0.0;   // lands on the upper belt
    double head_time = 0.0;   // leaves the head pulley
    double brake_time = 0.0;  // reaches the spoon
    double land_time = 0.0;   // rests on the lower belt
    double brake_speed = 0.0;
    double deceleration = 0.0;
    double brake_z = 0.0;

    Profile() {
        drop_time = std::sqrt(2.0 * kHopperDrop / kGravity);
        head_time = kHeadX / kBeltSpeed;
        // Free fall for f then constant braking for kSpoonTime covers the height difference:
        // g f^2 / 2 + g f kSpoonTime / 2 = kUpperZ - kLowerZ.
        const double fall =
            0.5 * (std::sqrt(kSpoonTime * kSpoonTime + 8.0 * (kUpperZ - kLowerZ) / kGravity) -
                   kSpoonTime);
        brake_time = head_time + fall;
        land_time = brake_time + kSpoonTime;
        brake_speed = kGravity * fall;
        deceleration = brake_speed / kSpoonTime;
        brake_z = kUpperZ - 0.5 * kGravity * fall * fall;
    }

    [[nodiscard]] Fall at(double age) const {
        if (age < drop_time) {
            return {kUpperZ + kHopperDrop - 0.5 * kGravity * age * age, -kGravity * age};
        }
        if (age < head_time) {
            return {kUpperZ, 0.0};
        }
        if (age < brake_time) {
            const double u = age - head_time;
            return {kUpperZ - 0.5 * kGravity * u * u, -kGravity * u};
        }
        if (age < land_time) {
            const double u = age - brake_time;
            return {brake_z - brake_speed * u + 0.5 * deceleration * u * u,
                    -brake_speed + deceleration * u};
        }
        return {kLowerZ, 0.0};
    }
};

// The horizontal path of a lane at lateral position y (turn radius kTurnY - y) after a distance
// sigma: straight along +x, a quarter circle to the left, straight along +y.
PathPoint path_at(double y, double sigma) {
    const double radius = kTurnY - y;
    PathPoint out;
    if (sigma < kTurnX) {
        out.p = {sigma, y};
        return out;
    }
    const double arc = 0.5 * pi * radius;
    if (sigma < kTurnX + arc) {
        const double phi = (sigma - kTurnX) / radius;
        const double c = std::cos(phi);
        const double s = std::sin(phi);
        out.p = {kTurnX + radius * s, kTurnY - radius * c};
        out.tangent = {c, s};
        out.normal = {-s, c};
        out.turn_rate = kBeltSpeed / radius;
        return out;
    }
    out.p = {kTurnX + radius, kTurnY + (sigma - kTurnX - arc)};
    out.tangent = {0.0, 1.0};
    out.normal = {-1.0, 0.0};
    return out;
}

}  // namespace

struct Conveyor::Impl {
    std::int64_t target = 0;
    std::uint64_t seed = 0;
    double occupancy = 0.0;
    double capacity = 0.0;
    std::int64_t first_row = 0;  // the oldest row alive at t = 0; its first slot has id 1
    Profile profile;
    std::array<Lane, kLanes> lanes{};
    std::array<SlotPlace, kSlotsPerRow> slots{};
    std::vector<std::size_t> all_slots;
    std::array<std::vector<std::size_t>, kLanes> lane_slots{};  // slot indices of each lane
    Layout layout;

    explicit Impl(const CaseParameters& parameters) : seed(parameters.seed) {
        if (parameters.particles < 0) {
            throw ValueError(fmt::format("conveyor: the particle count cannot be negative ({})",
                                         parameters.particles));
        }
        target = parameters.particles == 0 ? kDefaultParticles : parameters.particles;
        for (int l = 0; l < kLanes; ++l) {
            Lane& lane = lanes[static_cast<std::size_t>(l)];
            lane.y = (l - kMiddleLane) * kPitch;
            lane.radius = kTurnY - lane.y;
            const double length = kTurnX + 0.5 * pi * lane.radius + (kLowerEndY - kTurnY);
            lane.life = length / kBeltSpeed;
        }
        std::size_t index = 0;
        for (int k = 0; k < kLayers; ++k) {
            for (int l = k; l < kLanes - k; ++l) {
                all_slots.push_back(index);
                lane_slots[static_cast<std::size_t>(l)].push_back(index);
                slots[index++] = {k, l};
            }
        }
        for (const SlotPlace& slot : slots) {
            capacity += lanes[static_cast<std::size_t>(slot.lane)].life / kRowPeriod;
        }
        occupancy = static_cast<double>(target) / capacity;
        if (occupancy > 1.0) {
            throw ValueError(fmt::format(
                "conveyor: {} particles do not fit; the belts hold at most {} at steady state",
                target, static_cast<std::int64_t>(capacity)));
        }
        first_row = last_born(0.0) + 1;
        for (int l = 0; l < kLanes; ++l) {
            first_row = std::min(first_row, last_dead(0.0, l) + 1);
        }

        const double inner = lanes.back().radius;
        const double outer = lanes.front().radius;
        layout.belt_speed = kBeltSpeed;
        layout.belt_width = kBeltWidth;
        layout.upper_belt_z = kUpperZ;
        layout.head_pulley_x = kHeadX;
        layout.upper_landing_x = kBeltSpeed * profile.drop_time + 0.5 * kPitch;
        layout.lower_belt_z = kLowerZ;
        layout.lower_belt_x = kTurnX + kTurnY;
        // The inner lane lands last in y because its turn is the shortest.
        layout.lower_landing_y =
            kTurnY + kBeltSpeed * profile.land_time - kTurnX - 0.5 * pi * inner + 0.5 * kPitch;
        layout.lower_belt_end_y = kLowerEndY;
        layout.turn_x = kTurnX;
        layout.turn_y = kTurnY;
        layout.hood_radius = outer + 0.5 * kPitch + kHoodGap;
    }

    // The last row born by time t (t_j <= t), in the same arithmetic as the alive test.
    [[nodiscard]] static std::int64_t last_born(double t) {
        auto j = static_cast<std::int64_t>(std::floor(t / kRowPeriod));
        while (row_time(j + 1) <= t) {
            ++j;
        }
        while (row_time(j) > t) {
            --j;
        }
        return j;
    }

    // The last row whose slots in `lane` have left the domain by time t.
    [[nodiscard]] std::int64_t last_dead(double t, int lane) const {
        const double life = lanes[static_cast<std::size_t>(lane)].life;
        auto dead = [&](std::int64_t j) { return t - row_time(j) >= life; };
        auto j = static_cast<std::int64_t>(std::floor((t - life) / kRowPeriod));
        while (dead(j + 1)) {
            ++j;
        }
        while (!dead(j)) {
            --j;
        }
        return j;
    }

    [[nodiscard]] double max_time() const { return row_time(first_row + kMaxRowOffset); }

    void check_time(double t, const char* what) const {
        if (!(t >= 0.0 && t <= max_time())) {
            throw ValueError(fmt::format(
                "conveyor: {} at t = {} s is outside the run, which spans [0, {}] s (ids must "
                "stay below 10^8)",
                what, t, max_time()));
        }
    }

    void check_interval(double t0, double t1, const char* what) const {
        check_time(t0, what);
        check_time(t1, what);
        if (t1 < t0) {
            throw ValueError(
                fmt::format("conveyor: {} needs t0 <= t1, got ({}, {}]", what, t0, t1));
        }
    }

    [[nodiscard]] std::uint64_t slot_hash(std::int64_t j, std::size_t index) const {
        const auto key = static_cast<std::uint64_t>(j) * 64u + index;
        return mix_seed(seed, key);
    }

    [[nodiscard]] bool occupied(std::int64_t j, std::size_t index) const {
        return unit(mix_seed(slot_hash(j, index), 0)) < occupancy;
    }

    [[nodiscard]] SlotDraw draw(std::int64_t j, std::size_t index) const {
        SlotDraw d;
        // The same test that born_between and died_between count with.
        if (!occupied(j, index)) {
            return d;
        }
        const std::uint64_t h = slot_hash(j, index);
        d.occupied = true;
        d.radius = kRadiusMin + (kRadiusMax - kRadiusMin) * unit(mix_seed(h, 1));
        // Half the room left in the slot's box, less the margin.
        const double room = 0.5 * kPitch - d.radius - kMargin;
        d.along = room * (2.0 * unit(mix_seed(h, 2)) - 1.0);
        d.lateral = std::min(room, kLateralJitterMax) * (2.0 * unit(mix_seed(h, 3)) - 1.0);
        if (slots[index].layer > 0) {
            d.vertical = room * (2.0 * unit(mix_seed(h, 4)) - 1.0);
        }
        d.material = unit(mix_seed(h, 5)) < kOreFraction ? 1 : 2;
        return d;
    }

    // Occupied slots among `indices` in rows (j0, j1].
    [[nodiscard]] std::int64_t count_occupied(std::int64_t j0, std::int64_t j1,
                                              const std::vector<std::size_t>& indices) const {
        std::int64_t n = 0;
        for (std::int64_t j = j0 + 1; j <= j1; ++j) {
            for (const std::size_t index : indices) {
                n += occupied(j, index) ? 1 : 0;
            }
        }
        return n;
    }

    // How far the spoon lies below the bed's bottom at a given age. The spoon follows the
    // profile, so where the stream falls steeply a sphere resting above the profile point would
    // cut into the sloping plate; the offset is the largest such cut. On the turn the lanes'
    // ages shear across the stream, making the plate steeper there by up to sqrt(1 + (pi/2)^2).
    [[nodiscard]] double spoon_clearance(double age) const {
        const double slope = std::abs(profile.at(age).w) / kBeltSpeed;
        const double steepest = slope * std::sqrt(1.0 + 0.25 * pi * pi);
        // A sphere's centre can sit this far along the path from the point labelled with its age.
        const double shift = 0.5 * kPitch - kRadiusMin - kMargin + 0.5 * pi * kLateralJitterMax;
        return kRadiusMax * (std::sqrt(1.0 + steepest * steepest) - 1.0) + slope * (shift + 0.004);
    }
};

Conveyor::Conveyor(const CaseParameters& parameters)
    : impl_(std::make_shared<const Impl>(parameters)) {}

std::string Conveyor::description() const {
    return fmt::format("belt transfer station: {} rocks of 15-30 mm, 2.5 m/s belts at 90 degrees",
                       impl_->target);
}

ParticleState Conveyor::particles(double t) const {
    const Impl& m = *impl_;
    m.check_time(t, "particles");
    const std::int64_t newest = m.last_born(t);
    std::array<std::int64_t, kLanes> dead{};
    std::int64_t oldest = newest + 1;
    for (int l = 0; l < kLanes; ++l) {
        dead[static_cast<std::size_t>(l)] = m.last_dead(t, l);
        oldest = std::min(oldest, dead[static_cast<std::size_t>(l)] + 1);
    }

    ParticleState s;
    s.reserve(static_cast<std::size_t>(1.05 * static_cast<double>(m.target)) + 2 * kSlotsPerRow);
    std::array<PathPoint, kLanes> path{};
    for (std::int64_t j = oldest; j <= newest; ++j) {
        const double age = t - row_time(j);
        const Fall fall = m.profile.at(age);
        const double sigma = kBeltSpeed * age;
        for (std::size_t l = 0; l < kLanes; ++l) {
            path[l] = path_at(m.lanes[l].y, sigma);
        }
        for (std::size_t index = 0; index < m.slots.size(); ++index) {
            const SlotPlace& slot = m.slots[index];
            const auto lane = static_cast<std::size_t>(slot.lane);
            if (j <= dead[lane]) {
                continue;
            }
            const SlotDraw d = m.draw(j, index);
            if (!d.occupied) {
                continue;
            }
            const PathPoint& q = path[lane];
            // The jitter is fixed in the lane's heading frame, which turns with the lane.
            const glm::dvec2 horizontal = q.p + d.along * q.tangent + d.lateral * q.normal;
            const glm::dvec2 horizontal_velocity =
                kBeltSpeed * q.tangent + q.turn_rate * (d.along * q.normal - d.lateral * q.tangent);
            const double height =
                slot.layer == 0 ? d.radius : (slot.layer + 0.5) * kPitch + d.vertical;
            const auto id = static_cast<std::int32_t>(1 + (j - m.first_row) * kSlotsPerRow +
                                                      static_cast<std::int64_t>(index));
            s.push_back(id, {horizontal, fall.z + height}, {horizontal_velocity, fall.w},
                        {0.0, 0.0, q.turn_rate}, d.radius, d.material);
        }
    }
    return s;
}

std::vector<Surface> Conveyor::surfaces(double /*t*/) const {
    const Impl& m = *impl_;
    const double half = 0.5 * kBeltWidth;
    std::vector<Surface> out;

    // A rectangular funnel whose outlet sits just above the tallest sphere at birth.
    {
        const double outlet_z = kUpperZ + kHopperDrop + kLayers * kPitch + 0.005;
        const double top_z = outlet_z + 0.6;
        const std::array<glm::dvec3, 4> bottom{
            glm::dvec3{-0.08, -0.24, outlet_z}, glm::dvec3{0.08, -0.24, outlet_z},
            glm::dvec3{0.08, 0.24, outlet_z}, glm::dvec3{-0.08, 0.24, outlet_z}};
        const std::array<glm::dvec3, 4> top{
            glm::dvec3{-0.45, -0.6, top_z}, glm::dvec3{0.45, -0.6, top_z},
            glm::dvec3{0.45, 0.6, top_z}, glm::dvec3{-0.45, 0.6, top_z}};
        Surface hopper{"hopper", ensight::ElementType::quad4, {}, {}};
        for (std::size_t i = 0; i < 4; ++i) {
            const std::size_t n = (i + 1) % 4;
            append(hopper, quad_grid("hopper", 8, 8, [&](double u, double v) {
                       const glm::dvec3 b = bottom[i] + u * (bottom[n] - bottom[i]);
                       const glm::dvec3 a = top[i] + u * (top[n] - top[i]);
                       return b + v * (a - b);
                   }));
        }
        out.push_back(std::move(hopper));
    }

    out.push_back(quad_grid("upper_belt", 198, 6, [&](double u, double v) {
        return glm::dvec3{kUpperTailX + u * (kHeadX - kUpperTailX), -half + v * kBeltWidth,
                          kUpperZ};
    }));

    // A vertical plate along the outermost lane's arc, as tall as the stream while it turns.
    {
        const double radius = m.layout.hood_radius;
        const double end_age = (kTurnX + 0.5 * pi * m.lanes.front().radius) / kBeltSpeed;
        const double low = m.profile.at(end_age).z - 0.03;
        const double high = m.profile.at(kTurnX / kBeltSpeed).z + kLayers * kPitch + 0.03;
        out.push_back(quad_grid("hood", 48, 8, [&](double u, double v) {
            const double phi = 0.5 * pi * u;
            return glm::dvec3{kTurnX + radius * std::sin(phi), kTurnY - radius * std::cos(phi),
                              low + v * (high - low)};
        }));
    }

    // Under the braking stream: each line across the chute follows a lane's path, at the
    // height of the bed's bottom for the age that reaches that point, less the clearance.
    {
        const double start = kBeltSpeed * (m.profile.brake_time - 0.05);
        const double end = kBeltSpeed * m.profile.land_time;
        out.push_back(quad_grid("spoon", 40, 12, [&](double u, double v) {
            const double sigma = start + u * (end - start);
            const double age = sigma / kBeltSpeed;
            const PathPoint q = path_at(-half + v * kBeltWidth, sigma);
            return glm::dvec3{q.p, m.profile.at(age).z - m.spoon_clearance(age)};
        }));
    }

    out.push_back(quad_grid("lower_belt", 200, 6, [&](double u, double v) {
        return glm::dvec3{m.layout.lower_belt_x + half - v * kBeltWidth,
                          kLowerTailY + u * (kLowerEndY - kLowerTailY), kLowerZ};
    }));
    return out;
}

std::int64_t Conveyor::born_between(double t0, double t1) const {
    const Impl& m = *impl_;
    m.check_interval(t0, t1, "born_between");
    return m.count_occupied(m.last_born(t0), m.last_born(t1), m.all_slots);
}

std::int64_t Conveyor::died_between(double t0, double t1) const {
    const Impl& m = *impl_;
    m.check_interval(t0, t1, "died_between");
    std::int64_t n = 0;
    for (int l = 0; l < kLanes; ++l) {
        n += m.count_occupied(m.last_dead(t0, l), m.last_dead(t1, l),
                              m.lane_slots[static_cast<std::size_t>(l)]);
    }
    return n;
}

double Conveyor::steady_state_count() const {
    return impl_->occupancy * impl_->capacity;
}

const Conveyor::Layout& Conveyor::layout() const {
    return impl_->layout;
}

double Conveyor::occupancy() const {
    return impl_->occupancy;
}

double Conveyor::capacity() const {
    return impl_->capacity;
}

double Conveyor::max_time() const {
    return impl_->max_time();
}

}  // namespace granary::generate
