#include "tools/generate/ribbon_blender.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "core/error.h"
#include "tools/generate/mesh_builder.h"
#include "tools/generate/random.h"

namespace granary::generate {
namespace {

constexpr std::int64_t kDefaultParticles = 100'000;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct Candidate {
    glm::dvec3 position;
    int level;  // z index in half lattice cells; equal levels are exactly equal heights
};

// FCC sites (nearest-neighbour distance `spacing`) whose spheres fit inside the trough and
// the axial margins that leave room for the axial excursion.
std::vector<Candidate> lattice_sites(const RibbonBlenderGeometry& g) {
    const double a = g.lattice_spacing * std::numbers::sqrt2;  // cubic cell edge
    const double reach = g.radius - g.particle_radius - g.wall_gap;
    const double x_lo = g.particle_radius + g.wall_gap + g.axial_amplitude;
    const double x_hi = g.length - x_lo;
    const double z_hi = g.wall_height - g.particle_radius - g.wall_gap;
    constexpr double kBasis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
    const int nx = static_cast<int>((x_hi - x_lo) / a) + 1;
    const int ny = static_cast<int>(reach / a) + 1;
    const int nz = static_cast<int>((z_hi + reach) / a) + 1;
    std::vector<Candidate> out;
    for (int k = 0; k <= nz; ++k) {
        for (int j = -ny; j <= ny; ++j) {
            for (int i = 0; i <= nx; ++i) {
                for (const auto& b : kBasis) {
                    const glm::dvec3 p{x_lo + (i + b[0]) * a, (j + b[1]) * a,
                                       -reach + (k + b[2]) * a};
                    const bool in_x = p.x <= x_hi;
                    const bool in_section = p.z <= 0.0 ? p.y * p.y + p.z * p.z <= reach * reach
                                                       : std::abs(p.y) <= reach && p.z <= z_hi;
                    if (in_x && in_section) {
                        out.push_back({p, 2 * k + (b[2] > 0.0 ? 1 : 0)});
                    }
                }
            }
        }
    }
    return out;
}

// The core is the largest circle inscribed in the bed's cross-section for sphere centres: it
// touches the bottom of the trough and the free surface.
struct Core {
    double z;
    double radius;
};

Core core_for_surface(double surface, double reach) {
    return {0.5 * (surface - reach), 0.5 * (surface + reach)};
}

// Sites closer than half a diameter to the core's interface circle are left empty, so core and
// shell spheres stay at least one diameter apart whatever their relative motion.
enum class Region { core, shell, gap };

Region region_of(const glm::dvec3& p, const Core& core, double diameter) {
    const double d = std::hypot(p.y, p.z - core.z);
    if (d <= core.radius - 0.5 * diameter) {
        return Region::core;
    }
    if (d >= core.radius + 0.5 * diameter) {
        return Region::shell;
    }
    return Region::gap;
}

glm::dvec3 on_cylinder(double x, double radius, double angle) {
    return {x, radius * std::cos(angle), radius * std::sin(angle)};
}

}  // namespace

RibbonBlender::RibbonBlender(const CaseParameters& parameters) {
    const std::int64_t n = parameters.particles == 0 ? kDefaultParticles : parameters.particles;
    if (n < 1) {
        throw ValueError(fmt::format("ribbon-blender needs at least 1 particle, not {}", n));
    }
    const double diameter = 2.0 * g_.particle_radius;
    const double reach = g_.radius - g_.particle_radius - g_.wall_gap;
    const auto candidates = lattice_sites(g_);

    // Fill from the bottom: find the lowest level at which the bed (less the gap around the
    // core, which moves with the level) holds n spheres.
    std::map<int, double> level_height;
    for (const auto& c : candidates) {
        level_height.emplace(c.level, c.position.z);
    }
    std::int64_t capacity = 0;
    for (const auto& [level, height] : level_height) {
        const Core core = core_for_surface(height, reach);
        std::int64_t below = 0;
        std::vector<std::size_t> top;
        for (std::size_t i = 0; i < candidates.size(); ++i) {
            const auto& c = candidates[i];
            if (c.level > level || region_of(c.position, core, diameter) == Region::gap) {
                continue;
            }
            if (c.level == level) {
                top.push_back(i);
            } else {
                ++below;
            }
        }
        capacity = std::max<std::int64_t>(capacity, below + static_cast<std::int64_t>(top.size()));
        if (below + static_cast<std::int64_t>(top.size()) < n) {
            continue;
        }
        // The top level is only partly filled: pick its sites at random for a natural surface.
        Random random(mix_seed(parameters.seed, 1));
        for (std::size_t i = top.size(); i > 1; --i) {
            std::swap(top[i - 1], top[random.below(i)]);
        }
        top.resize(static_cast<std::size_t>(n - below));
        std::sort(top.begin(), top.end());
        std::size_t next_top = 0;
        for (std::size_t i = 0; i < candidates.size(); ++i) {
            const auto& c = candidates[i];
            const Region r = region_of(c.position, core, diameter);
            if (c.level > level || r == Region::gap) {
                continue;
            }
            if (c.level == level) {
                if (next_top == top.size() || top[next_top] != i) {
                    continue;
                }
                ++next_top;
            }
            sites_.push_back({c.position, r == Region::core});
        }
        // Ids rise with height, as a solver that fills the trough from the bottom would number
        // them.
        std::stable_sort(sites_.begin(), sites_.end(),
                         [](const Site& a, const Site& b) { return a.position.z < b.position.z; });
        free_surface_ = height;
        core_z_ = core.z;
        core_radius_ = core.radius;
        return;
    }
    throw ValueError(fmt::format(
        "ribbon-blender holds at most {} spheres of 6 mm at 1.1-diameter spacing; asked for {}",
        capacity, n));
}

std::string RibbonBlender::description() const {
    return fmt::format("ribbon blender: {} spheres of 6 mm, two helical ribbons at 30 rpm",
                       sites_.size());
}

ParticleState RibbonBlender::particles(double t) const {
    ParticleState s;
    s.reserve(sites_.size());
    const double nu = kTwoPi / g_.axial_period;
    const double shift = g_.axial_amplitude * std::sin(nu * t);
    const double shift_rate = g_.axial_amplitude * nu * std::cos(nu * t);
    const double angle = g_.core_spin * t;
    const double c = std::cos(angle);
    const double sn = std::sin(angle);
    for (std::size_t i = 0; i < sites_.size(); ++i) {
        const auto& site = sites_[i];
        const auto id = static_cast<std::int32_t>(i + 1);
        const std::int32_t material = site.position.x < 0.5 * g_.length ? 1 : 2;
        if (site.core) {
            // Rigid rotation about the core axis (parallel to x through z = core_z) while the
            // core drifts in -x.
            const double y0 = site.position.y;
            const double z0 = site.position.z - core_z_;
            const glm::dvec3 p{site.position.x - shift, y0 * c - z0 * sn,
                               core_z_ + y0 * sn + z0 * c};
            const glm::dvec3 v{-shift_rate, -g_.core_spin * (p.z - core_z_), g_.core_spin * p.y};
            s.push_back(id, p, v, {g_.core_spin, 0.0, 0.0}, g_.particle_radius, material);
        } else {
            const glm::dvec3 p{site.position.x + shift, site.position.y, site.position.z};
            s.push_back(id, p, {shift_rate, 0.0, 0.0}, {0.0, 0.0, 0.0}, g_.particle_radius,
                        material);
        }
    }
    return s;
}

bool RibbonBlender::inside_trough(const glm::dvec3& p) const {
    constexpr double kTolerance = 1e-9;
    const double r = g_.particle_radius;
    const bool in_x = p.x >= r - kTolerance && p.x <= g_.length - r + kTolerance;
    const bool in_section = p.z <= 0.0 ? std::hypot(p.y, p.z) <= g_.radius - r + kTolerance
                                       : std::abs(p.y) <= g_.radius - r + kTolerance;
    return in_x && in_section && p.z <= g_.wall_height - r + kTolerance;
}

std::vector<Surface> RibbonBlender::surfaces(double t) const {
    const double L = g_.length;
    const double R = g_.radius;
    const double H = g_.wall_height;
    Surface trough = quad_grid("trough", 48, 20, [&](double u, double v) {
        return on_cylinder(v * L, R, std::numbers::pi * (1.0 + u));
    });
    for (const double side : {-1.0, 1.0}) {
        append(trough, quad_grid("wall", 20, 8, [&](double u, double v) {
                   return glm::dvec3{u * L, side * R, v * H};
               }));
    }
    for (const double x : {0.0, L}) {
        append(trough, quad_grid("end", 24, 12, [&](double u, double v) {
                   const double y = R * (2.0 * u - 1.0);
                   const double bottom = -std::sqrt(std::max(0.0, R * R - y * y));
                   return glm::dvec3{x, y, bottom + v * (H - bottom)};
               }));
    }

    const double turn = g_.ribbon_speed * t;
    const double x0 = 0.01;
    const double span = L - 2.0 * x0;
    const double turns = span / g_.ribbon_pitch;
    auto ribbon = [&](std::string name, double inner, double handedness, double phase) {
        return triangle_grid(std::move(name), 240, 3, [=, this](double u, double v) {
            const double angle = handedness * kTwoPi * turns * u + turn + phase;
            return on_cylinder(x0 + u * span, inner + v * g_.ribbon_width, angle);
        });
    };
    Surface outer = ribbon("outer_ribbon", g_.outer_ribbon_inner_radius, 1.0, 0.0);
    Surface inner = ribbon("inner_ribbon", g_.inner_ribbon_inner_radius, -1.0, std::numbers::pi);
    Surface shaft = quad_grid("shaft", 24, 10, [&](double u, double v) {
        return on_cylinder(v * L, g_.shaft_radius, kTwoPi * u + turn);
    });
    return {std::move(trough), std::move(outer), std::move(inner), std::move(shaft)};
}

}  // namespace granary::generate
