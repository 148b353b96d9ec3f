#pragma once
// Assembles one .vtp from arrays whose sizes are known but whose bytes come from elsewhere
// (spool files, memory, or generated on the fly): writes the XML header with each array's
// offset into the raw appended block, then the arrays, into a staged file committed in place.
// Shared by the streaming writer and the in-memory convenience functions.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/staged_file.h"
#include "formats/vtk_xml/value_type.h"

namespace granary::vtk_xml {

/// Where an array sits in the PolyData piece.
enum class Section { point_data, cell_data, points, verts, lines, polys };

/// One array of the appended block and the function that writes its bytes.
struct AppendedArray {
    Section section = Section::point_data;
    ArraySpec spec;
    /// Values, not tuples: tuples x components.
    std::uint64_t value_count = 0;
    /// Must write exactly value_count * size_of(spec.type) bytes to the file it is given.
    std::function<void(StagedFile&)> write_bytes;
};

/// A small Float64 array of the dataset's field data (e.g. "TimeValue"), written as text.
struct FieldArray {
    std::string name;
    std::vector<double> values;
};

/// The element counts of the one piece.
struct PieceCounts {
    std::uint64_t points = 0;
    std::uint64_t verts = 0;
    std::uint64_t lines = 0;
    std::uint64_t polys = 0;
};

/// Writes the whole file to `path`; arrays may come in any order (they are grouped by section).
void write_polydata_document(const std::filesystem::path& path, const PieceCounts& counts,
                             const std::vector<FieldArray>& field_data,
                             const std::vector<AppendedArray>& arrays);

/// Writes `count` Int64 values first, first + step, ... in bounded pieces.
void write_int64_sequence(StagedFile& out, std::int64_t first, std::int64_t step,
                          std::uint64_t count);

}  // namespace granary::vtk_xml
