#pragma once
// What the `granary isosurface` summary reports of a triangle mesh: its area, whether it is
// closed, and the volume it encloses.

#include <optional>

#include "filters/continuum/isosurface.h"

namespace granary::continuum {

/// The sum of the triangles' areas.
[[nodiscard]] double surface_area(const SurfaceMesh& mesh);

/// Whether every edge is shared by exactly two triangles, traversed once each way (a closed,
/// consistently wound surface).
[[nodiscard]] bool is_closed(const SurfaceMesh& mesh);

/// The volume a closed mesh encloses (divergence theorem: the signed tetrahedra from the origin
/// to each triangle), positive when its triangles face outwards; nullopt when it is not closed.
[[nodiscard]] std::optional<double> enclosed_volume(const SurfaceMesh& mesh);

}  // namespace granary::continuum
