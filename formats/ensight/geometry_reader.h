#pragma once
// Reads EnSight 6 and Gold geometry files, ASCII or binary (ensight-format.md §3, §4).

#include <optional>
#include <string>
#include <vector>

#include "formats/ensight/ensight_data.h"
#include "formats/ensight/step_source.h"

namespace granary::ensight {

/// Everything one step of a geometry file holds.
struct Geometry {
    std::string description1;
    std::string description2;
    IdMode node_ids = IdMode::off;
    IdMode element_ids = IdMode::off;
    /// Unstructured parts in file order. Connectivity is always 0-based into the part's own
    /// nodes (EnSight 6's global ids/positions are resolved); each part holds only its nodes.
    std::vector<Part> parts;
    /// Names of parts present but not decoded (structured `block` parts), in file order.
    std::vector<std::string> unsupported_parts;
    /// The byte order of a binary file, as found.
    std::optional<ByteOrder> byte_order;
    /// Where reading stopped (just after END TIME STEP when there was one).
    std::size_t end_offset = 0;
    std::size_t end_line = 1;
};

/// Reads one step of geometry. Throws FormatError naming file and line or byte offset.
Geometry read_geometry(const StepSource& source, Dialect dialect);

}  // namespace granary::ensight
