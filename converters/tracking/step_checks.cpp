#include "converters/tracking/step_checks.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <string_view>

#include "core/error.h"

namespace granary::tracking {
namespace {

/// `values` must hold `width` floats per particle, or none.
void check_width(std::string_view what, std::span<const float> values, std::size_t n,
                 std::size_t width) {
    if (!values.empty() && values.size() != width * n) {
        throw ValueError(fmt::format(
            "particle tracker: {} holds {} values for {} particles ({} per particle, or none)",
            what, values.size(), n, width));
    }
}

/// Every value of `values` must be finite (and ≥ 0 where `non_negative`).
void check_values(std::string_view what, std::span<const float> values, std::size_t width,
                  bool non_negative = false) {
    const auto bad = std::find_if(values.begin(), values.end(), [&](float v) {
        return !std::isfinite(v) || (non_negative && v < 0.0F);
    });
    if (bad != values.end()) {
        throw ValueError(fmt::format("particle tracker: the {} of particle {} is {}", what,
                                     (bad - values.begin()) / static_cast<std::ptrdiff_t>(width),
                                     non_negative ? "negative or not finite" : "not finite"));
    }
}

}  // namespace

void check_options(const TrackerOptions& options) {
    if (!std::isfinite(options.search_fraction) || options.search_fraction <= 0.0) {
        throw ValueError(fmt::format("particle tracker: search_fraction must be positive, not {}",
                                     options.search_fraction));
    }
    if (!std::isfinite(options.search_radius) || options.search_radius < 0.0) {
        throw ValueError(
            fmt::format("particle tracker: search_radius must be 0 or positive, not {}",
                        options.search_radius));
    }
    if (options.candidates == 0 || options.candidates > 64) {
        throw ValueError(fmt::format("particle tracker: candidates must be 1 to 64, not {}",
                                     options.candidates));
    }
    for (const double w : {options.velocity_weight, options.spin_weight, options.jump_fraction}) {
        if (!std::isfinite(w) || w < 0.0) {
            throw ValueError(fmt::format(
                "particle tracker: weights and the jump fraction must be 0 or positive, not {}",
                w));
        }
    }
}

void check_step(const StepParticles& step, const TrackerOptions& options, double dt) {
    if (!std::isfinite(dt)) {
        throw ValueError("particle tracker: the time step dt is not finite");
    }
    if (step.xyz.size() % 3 != 0) {
        throw ValueError(fmt::format("particle tracker: xyz holds {} values, not 3 per particle",
                                     step.xyz.size()));
    }
    const std::size_t n = step.xyz.size() / 3;
    if (n >= std::numeric_limits<std::uint32_t>::max()) {
        throw ValueError(
            fmt::format("particle tracker: {} particles in one step, more than it can index", n));
    }
    check_width("velocity", step.velocity, n, 3);
    check_width("radius", step.radius, n, 1);
    check_width("angular_velocity", step.angular_velocity, n, 3);
    check_width("kind", step.kind, n, 1);
    if (step.radius.empty() && n > 0 && options.search_radius <= 0.0) {
        throw ValueError(
            "particle tracker: a step has no radii and TrackerOptions::search_radius is 0; "
            "give radii or an absolute search radius");
    }
    check_values("position", step.xyz, 3);
    check_values("velocity", step.velocity, 3);
    check_values("radius", step.radius, 1, true);
    check_values("angular velocity", step.angular_velocity, 3);
    check_values("kind", step.kind, 1);
}

}  // namespace granary::tracking
