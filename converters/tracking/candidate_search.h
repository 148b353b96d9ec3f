#pragma once
// The candidate links between two steps and their costs (internal to converters/tracking):
// for each previous-step particle, the next-step particles of its kind and radius nearest to
// where it is predicted, scored so that the cheapest consistent linking is the likeliest one.

#include <cstddef>
#include <span>
#include <vector>

#include "converters/tracking/point_grid.h"
#include "converters/tracking/sparse_assignment.h"

namespace granary::tracking {

/// One step's particle arrays (any may be empty but xyz), in the tracker's storage order.
struct StepArrays {
    std::span<const float> xyz;
    std::span<const float> velocity;
    std::span<const float> radius;
    std::span<const float> angular_velocity;
    std::span<const float> kind;

    [[nodiscard]] std::size_t count() const { return xyz.size() / 3; }
};

/// How a pair is scored: its squared prediction miss over the squared gate, plus the squared
/// changes of velocity (times dt, over the gate) and of angular velocity (times dt), each with
/// its weight; a pair is a candidate only within the gate.
struct PairScoring {
    double search_fraction = 8.0;  ///< gate = this × the previous particle's radius …
    double search_radius = 0.0;    ///< … or this, without radii
    double dt = 0.0;
    double velocity_weight = 0.0;
    double spin_weight = 0.0;
    std::size_t per_particle = 6;  ///< candidates kept per previous particle, nearest first
    /// Radii closer than this relative difference are the same particle's.
    double radius_tolerance = 1e-4;

    [[nodiscard]] double gate(const StepArrays& previous, std::size_t i) const;
};

/// The parts of one pair's cost, for the statistics that weigh the next step's terms.
struct PairTerms {
    double miss = 0.0;      ///< squared prediction miss over the squared gate
    double velocity = 0.0;  ///< squared velocity change · dt² over the squared gate
    double spin = 0.0;      ///< squared angular velocity change · dt²
};

/// Candidates of every previous particle: `ahead` holds the previous particles' predicted
/// points (m0), `grid` the next step's (m1) in its sorted order, which `next` follows.
SparseCosts find_candidates(const StepArrays& previous, const std::vector<grid::Point>& ahead,
                            const StepArrays& next, const grid::PointGrid& grid,
                            const PairScoring& scoring);

/// Whether next-step particle k may be previous-step particle i: the same kind (where both
/// steps have kinds) and radius (where both have radii).
bool same_particle_class(const StepArrays& previous, std::size_t i, const StepArrays& next,
                         std::size_t k, double radius_tolerance);

/// The terms of the pair (previous i, next k).
PairTerms pair_terms(const StepArrays& previous, std::size_t i, const grid::Point& ahead,
                     const StepArrays& next, std::size_t k, const grid::Point& back,
                     const PairScoring& scoring);

}  // namespace granary::tracking
