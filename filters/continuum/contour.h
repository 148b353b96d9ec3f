#pragma once
// Contour lines of a slice's field: marching triangles over the slice mesh, the segments joined
// into polylines through the mesh edges they share.

#include <array>
#include <cstdint>
#include <vector>

#include "filters/continuum/grid_slice.h"

namespace granary::continuum {

/// Polylines: line n is points[line_starts[n]] .. points[line_starts[n + 1] - 1]. A closed line
/// repeats its first point at its end.
struct Polylines {
    std::vector<std::array<float, 3>> points;
    /// Size: lines + 1 (a single 0 when there are no lines).
    std::vector<std::uint32_t> line_starts;
};

/// The lines where the slice's values equal each of `levels`, level by level in the given
/// order. Throws ValueError for a non-finite level.
[[nodiscard]] Polylines contour_slice(const SliceMesh& slice, const std::vector<float>& levels);

}  // namespace granary::continuum
