#pragma once
// Candidate links for particles whose velocity jumped within the step (internal to
// converters/tracking): a contact can change a velocity abruptly (a landing on a belt, a pick-up
// by a gas jet), and the displacement then lies between v0·dt and v1·dt, not near the
// trapezoid prediction. Meant for the few particles the prediction left unlinked.

#include <cstddef>
#include <vector>

#include "converters/tracking/candidate_search.h"

namespace granary::tracking {

/// The particles of both steps still unlinked and their candidates, in local numbering: row q
/// is previous particle rows[q], column m is next particle columns[m].
struct JumpCandidates {
    std::vector<grid::Index> rows;
    std::vector<grid::Index> columns;
    SparseCosts costs;
};

/// Pairs of unlinked particles (next_of / previous_of hold grid::kNone) whose displacement
/// lies within `gate(i)` of the segment [v0·dt, v1·dt], scored by that distance squared over
/// the gate squared. The gate is jump_fraction × radius, or without radii the absolute
/// search_radius scaled by jump_fraction / search_fraction. Both steps need velocities. Gives no
/// candidates, with a warning, when the search would compare more than 16 pairs per particle (a
/// wrong dt sends every particle far).
JumpCandidates find_jump_candidates(const StepArrays& previous, const StepArrays& next,
                                    const std::vector<grid::Index>& next_of,
                                    const std::vector<grid::Index>& previous_of, double dt,
                                    double jump_fraction, double search_fraction,
                                    double search_radius, double radius_tolerance);

}  // namespace granary::tracking
