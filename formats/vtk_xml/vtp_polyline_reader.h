#pragma once
// Polylines from a VTK XML PolyData file (.vtp: `granary pathlines` output, or ParaView's), for
// drawing pathlines and streamlines as tubes. Read with VTK's own XML reader, so every encoding
// ParaView writes (ascii, base64, appended, compressed) is understood.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace granary::vtk_xml {

struct Polylines {
    std::vector<float> xyz;                  ///< 3 per point, lines one after another
    std::vector<std::uint32_t> line_starts;  ///< first point of each line, then the total
    /// Per point, the point-data array asked for (empty when not asked or absent).
    std::vector<float> values;
    /// The names of every point-data array of the file, in file order.
    std::vector<std::string> point_arrays;
    [[nodiscard]] std::size_t line_count() const {
        return line_starts.empty() ? 0 : line_starts.size() - 1;
    }
};

/// The lines (and polylines) of `path`; with `array`, that point-data array per point (a
/// vector array by its magnitude). Throws FormatError naming the file when VTK cannot read it,
/// ValueError naming the arrays it has when `array` is missing.
Polylines read_vtp_polylines(const std::filesystem::path& path, const std::string& array = "");

}  // namespace granary::vtk_xml
