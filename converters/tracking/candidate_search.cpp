#include "converters/tracking/candidate_search.h"

#include <oneapi/tbb/parallel_for.h>

#include <cmath>
#include <utility>

namespace granary::tracking {
namespace {

using grid::Index;
using grid::Vec;
using grid::vec_at;

double squared_change(std::span<const float> a, std::size_t i, std::span<const float> b,
                      std::size_t k) {
    if (a.empty() || b.empty()) {
        return 0.0;
    }
    const Vec d = vec_at(b, k) - vec_at(a, i);
    return glm::dot(d, d);
}

}  // namespace

bool same_particle_class(const StepArrays& previous, std::size_t i, const StepArrays& next,
                         std::size_t k, double radius_tolerance) {
    if (!previous.kind.empty() && !next.kind.empty() && previous.kind[i] != next.kind[k]) {
        return false;
    }
    if (!previous.radius.empty() && !next.radius.empty()) {
        const double r0 = previous.radius[i];
        const double r1 = next.radius[k];
        return std::abs(r1 - r0) <= radius_tolerance * std::max(r0, r1);
    }
    return true;
}

double PairScoring::gate(const StepArrays& previous, std::size_t i) const {
    return previous.radius.empty() ? search_radius
                                   : search_fraction * static_cast<double>(previous.radius[i]);
}

PairTerms pair_terms(const StepArrays& previous, std::size_t i, const grid::Point& ahead,
                     const StepArrays& next, std::size_t k, const grid::Point& back,
                     const PairScoring& scoring) {
    const double gate = scoring.gate(previous, i);
    const double inverse_gate2 = gate > 0.0 ? 1.0 / (gate * gate) : 0.0;
    const Vec miss = Vec(back) - Vec(ahead);
    const double dt2 = scoring.dt * scoring.dt;
    PairTerms t;
    t.miss = glm::dot(miss, miss) * inverse_gate2;
    t.velocity = squared_change(previous.velocity, i, next.velocity, k) * dt2 * inverse_gate2;
    t.spin = squared_change(previous.angular_velocity, i, next.angular_velocity, k) * dt2;
    return t;
}

SparseCosts find_candidates(const StepArrays& previous, const std::vector<grid::Point>& ahead,
                            const StepArrays& next, const grid::PointGrid& grid,
                            const PairScoring& scoring) {
    const std::size_t n0 = previous.count();
    const std::size_t slots = scoring.per_particle;
    std::vector<std::uint32_t> found(n0 * slots);
    std::vector<double> cost(n0 * slots);
    std::vector<std::uint32_t> count(n0, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n0, grid::kGrain),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                          grid::PointGrid::Cursor cursor;
                          std::vector<grid::Near> near;
                          for (auto i = range.begin(); i != range.end(); ++i) {
                              grid.nearest(
                                  ahead[i], scoring.gate(previous, i), slots, cursor,
                                  [&](Index k) {
                                      return same_particle_class(previous, i, next, k,
                                                                 scoring.radius_tolerance);
                                  },
                                  near);
                              for (const auto& n : near) {
                                  const auto t = pair_terms(previous, i, ahead[i], next, n.sorted,
                                                            grid.point(n.sorted), scoring);
                                  const auto slot = slots * i + count[i]++;
                                  found[slot] = n.sorted;
                                  cost[slot] = t.miss + scoring.velocity_weight * t.velocity +
                                               scoring.spin_weight * t.spin;
                              }
                          }
                      });
    std::vector<std::uint32_t> begin(n0 + 1, 0);
    for (std::size_t i = 0; i < n0; ++i) {
        begin[i + 1] = begin[i] + count[i];
    }
    SparseCosts costs;
    costs.row_begin = std::move(begin);
    costs.column.resize(costs.row_begin[n0]);
    costs.cost.resize(costs.row_begin[n0]);
    for (std::size_t i = 0; i < n0; ++i) {
        for (std::uint32_t m = 0; m < count[i]; ++m) {
            costs.column[costs.row_begin[i] + m] = found[slots * i + m];
            costs.cost[costs.row_begin[i] + m] = cost[slots * i + m];
        }
    }
    return costs;
}

}  // namespace granary::tracking
