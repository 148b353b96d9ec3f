#pragma once
// Triangles of a part's surface elements, for export and rendering: tria3 as they are, quad4
// split along a diagonal, tria6/quad8 by their corner nodes, nsided polygons as fans. Lines,
// points and volume elements have no surface of their own here and are counted as skipped.

#include <cstdint>
#include <string>
#include <vector>

#include "formats/store/step_content.h"

namespace granary::filters {

struct TriangleSurface {
    std::vector<std::uint32_t> triangles;  ///< three node indices per triangle
    /// For each triangle, its element's index among the part's elements in block order (for
    /// per-element values).
    std::vector<std::uint32_t> element;
    /// Element types left out, with their counts.
    std::vector<std::pair<std::string, std::uint64_t>> skipped;
};

/// Throws ValueError when a block's connectivity does not hold its element count.
[[nodiscard]] TriangleSurface triangulate(const store::PartStep& part);

}  // namespace granary::filters
