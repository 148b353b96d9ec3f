#pragma once
// The checks on what a caller hands the particle tracker (internal to converters/tracking).

#include "converters/tracking/particle_tracker.h"

namespace granary::tracking {

/// Throws ValueError unless `step` is well formed (sizes that fit, finite values, radii ≥ 0)
/// and usable with `options` (radii or an absolute search radius), and `dt` is finite.
void check_step(const StepParticles& step, const TrackerOptions& options, double dt);

/// Throws ValueError unless `options` are usable.
void check_options(const TrackerOptions& options);

}  // namespace granary::tracking
