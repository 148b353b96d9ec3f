#include "converters/tracking/jump_candidates.h"

#include <algorithm>
#include <cmath>

#include "core/log.h"

namespace granary::tracking {
namespace {

using grid::Index;
using grid::kNone;
using grid::Point;
using grid::Vec;
using grid::vec_at;

// The search may compare at most this many pairs per particle of the two steps.
constexpr std::size_t kPairsPerParticle = 16;

std::vector<Index> unlinked(const std::vector<Index>& partner) {
    std::vector<Index> left;
    for (std::size_t i = 0; i < partner.size(); ++i) {
        if (partner[i] == kNone) {
            left.push_back(static_cast<Index>(i));
        }
    }
    return left;
}

/// The squared distance from x1 − x0 to the segment [v0·dt, v1·dt].
double segment_distance2(const Vec& x0, const Vec& v0, const Vec& x1, const Vec& v1, double dt) {
    const Vec a = dt * v0;
    const Vec ab = dt * v1 - a;
    const Vec off = x1 - x0 - a;
    const double ab2 = glm::dot(ab, ab);
    const double t = ab2 > 0.0 ? std::clamp(glm::dot(off, ab) / ab2, 0.0, 1.0) : 0.0;
    const Vec d = off - t * ab;
    return glm::dot(d, d);
}

}  // namespace

JumpCandidates find_jump_candidates(const StepArrays& previous, const StepArrays& next,
                                    const std::vector<Index>& next_of,
                                    const std::vector<Index>& previous_of, double dt,
                                    double jump_fraction, double search_fraction,
                                    double search_radius, double radius_tolerance) {
    JumpCandidates j;
    j.rows = unlinked(next_of);
    j.columns = unlinked(previous_of);
    j.costs.row_begin.assign(j.rows.size() + 1, 0);
    if (j.rows.empty() || j.columns.empty()) {
        return j;
    }
    const auto gate = [&](Index i) {
        return previous.radius.empty() ? search_radius * jump_fraction / search_fraction
                                       : jump_fraction * static_cast<double>(previous.radius[i]);
    };
    std::vector<Point> points(j.columns.size());
    double fastest1 = 0.0;
    for (std::size_t m = 0; m < j.columns.size(); ++m) {
        points[m] = Point(vec_at(next.xyz, j.columns[m]));
        fastest1 = std::max(fastest1, glm::length(vec_at(next.velocity, j.columns[m])));
    }
    // The segment lies within max(|v0|, |v1|)·dt of the origin, so a pair within the gate of it
    // lies within this reach of x0.
    double reach = 0.0;
    for (const Index i : j.rows) {
        reach = std::max(
            reach,
            gate(i) + std::abs(dt) * std::max(glm::length(vec_at(previous.velocity, i)), fastest1));
    }
    grid::PointGrid near;
    near.build(points, reach > 0.0 ? 2.0 * reach : 1.0);
    grid::PointGrid::Cursor cursor;
    std::size_t pairs = 0;
    for (const Index i : j.rows) {
        pairs += near.count_near(vec_at(previous.xyz, i), cursor);
    }
    if (pairs > kPairsPerParticle * (previous.count() + next.count())) {
        log::warn(
            "particle tracker: {} particles unlinked by prediction; the velocity-jump search "
            "would compare {} pairs and is skipped (is dt right?)",
            j.rows.size(), pairs);
        return j;
    }
    for (std::size_t q = 0; q < j.rows.size(); ++q) {
        const Index i = j.rows[q];
        const Vec x0 = vec_at(previous.xyz, i);
        const Vec v0 = vec_at(previous.velocity, i);
        const double g2 = gate(i) * gate(i);
        near.visit_near(x0, cursor, [&](Index sorted, const Point& x1) {
            const Index m = near.order()[sorted];
            if (!same_particle_class(previous, i, next, j.columns[m], radius_tolerance)) {
                return;
            }
            const double d2 =
                segment_distance2(x0, v0, Vec(x1), vec_at(next.velocity, j.columns[m]), dt);
            if (d2 <= g2) {
                j.costs.column.push_back(m);
                j.costs.cost.push_back(d2 / g2);
            }
        });
        j.costs.row_begin[q + 1] = static_cast<std::uint32_t>(j.costs.column.size());
    }
    return j;
}

}  // namespace granary::tracking
