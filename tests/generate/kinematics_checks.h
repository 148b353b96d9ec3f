#pragma once
// Checks shared by the case tests: velocity against a central difference of positions, and
// sphere overlaps.

#include <vector>

#include "tools/generate/dem_case.h"

namespace granary::generate::testing {

/// |v(t) − (p(t+h) − p(t−h)) / 2h| for every particle present at t−h, t and t+h (matched by id).
std::vector<double> central_difference_errors(const DemCase& c, double t, double h);

/// The value below which a fraction q of `values` lies (q in [0, 1]).
double quantile(std::vector<double> values, double q);

struct OverlapSummary {
    std::size_t overlapping_pairs = 0;
    /// Largest (r_i + r_j − |p_i − p_j|) / (r_i + r_j) over all pairs, 0 when none overlap.
    double max_relative_overlap = 0.0;
};

/// Finds overlapping sphere pairs with a uniform grid (exact, not sampled).
OverlapSummary overlaps(const ParticleState& s);

}  // namespace granary::generate::testing
