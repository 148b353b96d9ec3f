#pragma once
// The layout of one .vtp with a raw appended block, shared by every writer: the arrays grouped
// by section in XML order, each one's offset into the appended block (its UInt64 byte count,
// then its bytes), and the XML header that declares them. Two ways of filling it use this one
// layout: write_polydata_document() writes arrays whose bytes come from memory or are generated,
// front to back; PolyDataStreamWriter places streamed arrays at their offsets as they arrive.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/staged_file.h"
#include "formats/vtk_xml/value_type.h"

namespace granary::vtk_xml {

/// Where an array sits in the PolyData piece.
enum class Section { point_data, cell_data, points, verts, lines, polys };

/// One array of the appended block: where it belongs, what it holds, how many values.
struct ArrayEntry {
    Section section = Section::point_data;
    ArraySpec spec;
    /// Values, not tuples: tuples x components.
    std::uint64_t value_count = 0;
};

/// An array and the function that writes its bytes (for write_polydata_document).
struct AppendedArray {
    ArrayEntry entry;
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

/// Where each array goes: `order` lists the arrays' indices as the file holds them, `offsets[i]`
/// is array i's offset from the byte after the '_' that opens the appended block (where its
/// byte count starts). An array's offset never depends on its own length, so the last one may
/// grow after the layout is made.
struct AppendedLayout {
    std::vector<std::size_t> order;
    std::vector<std::uint64_t> offsets;
};

/// Lays out `arrays` (in any order: they are grouped by section).
[[nodiscard]] AppendedLayout lay_out(std::span<const ArrayEntry> arrays);

/// Bytes of an array's values (without its byte count).
[[nodiscard]] std::uint64_t byte_count(const ArrayEntry& array);

/// The XML from the start of the file to the '_' that opens the appended block, inclusive. With
/// `padded_size`, spaces before <AppendedData> make it exactly that long (a header reserved
/// before its counts were known); ValueError if it is longer.
[[nodiscard]] std::string polydata_header(const std::filesystem::path& path,
                                          const PieceCounts& counts,
                                          const std::vector<FieldArray>& field_data,
                                          std::span<const ArrayEntry> arrays,
                                          const AppendedLayout& layout,
                                          std::size_t padded_size = 0);

/// What follows the appended block's last byte.
[[nodiscard]] std::string_view polydata_footer();

/// ValueError naming `path` if a field-data value is not finite.
void check_field_data(const std::filesystem::path& path, const FieldArray& field);

/// Writes the whole file to `path` front to back and commits it in place.
void write_polydata_document(const std::filesystem::path& path, const PieceCounts& counts,
                             const std::vector<FieldArray>& field_data,
                             const std::vector<AppendedArray>& arrays);

/// Passes `count` Int64 values first, first + step, ... to `put` in bounded pieces.
void write_int64_sequence(const std::function<void(std::span<const std::int64_t>)>& put,
                          std::int64_t first, std::int64_t step, std::uint64_t count);
/// The same, appended to `out`.
void write_int64_sequence(StagedFile& out, std::int64_t first, std::int64_t step,
                          std::uint64_t count);

}  // namespace granary::vtk_xml
