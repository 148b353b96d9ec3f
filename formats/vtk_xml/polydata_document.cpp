#include "formats/vtk_xml/polydata_document.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"
#include "formats/vtk_xml/xml_text.h"

namespace granary::vtk_xml {
namespace {

constexpr std::size_t kOutputBuffer = std::size_t{1} << 20;

struct SectionTag {
    Section section;
    const char* element;
};

// XML order of the piece's children; the appended block follows the same order.
constexpr std::array<SectionTag, 6> kSections{{
    {Section::point_data, "PointData"},
    {Section::cell_data, "CellData"},
    {Section::points, "Points"},
    {Section::verts, "Verts"},
    {Section::lines, "Lines"},
    {Section::polys, "Polys"},
}};

std::uint64_t byte_count(const AppendedArray& array) {
    return array.value_count * size_of(array.spec.type);
}

std::string field_data_xml(const std::vector<FieldArray>& field_data) {
    if (field_data.empty()) {
        return {};
    }
    std::string xml = "    <FieldData>\n";
    for (const auto& field : field_data) {
        xml += fmt::format(
            "      <DataArray type=\"Float64\" Name=\"{}\" NumberOfTuples=\"{}\" "
            "format=\"ascii\">",
            xml_attribute(field.name), field.values.size());
        // fmt's shortest form reads back to the same double.
        for (std::size_t i = 0; i < field.values.size(); ++i) {
            xml += i == 0 ? "" : " ";
            xml += fmt::format("{}", field.values[i]);
        }
        xml += "</DataArray>\n";
    }
    xml += "    </FieldData>\n";
    return xml;
}

}  // namespace

void write_polydata_document(const std::filesystem::path& path, const PieceCounts& counts,
                             const std::vector<FieldArray>& field_data,
                             const std::vector<AppendedArray>& arrays) {
    for (const auto& field : field_data) {
        if (!std::all_of(field.values.begin(), field.values.end(),
                         [](double v) { return std::isfinite(v); })) {
            throw ValueError(fmt::format("field data '{}' of '{}' holds a value that is not finite",
                                         field.name, path.string()));
        }
    }

    std::vector<const AppendedArray*> ordered;
    std::string xml = fmt::format(
        "<?xml version=\"1.0\"?>\n"
        "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"{}\" header_type=\"UInt64\">\n"
        "  <PolyData>\n",
        native_byte_order());
    xml += field_data_xml(field_data);
    xml += fmt::format(
        "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" "
        "NumberOfStrips=\"0\" NumberOfPolys=\"{}\">\n",
        counts.points, counts.verts, counts.lines, counts.polys);
    // Every array in the raw block is preceded by its byte count as a UInt64.
    std::uint64_t offset = 0;
    for (const auto& [section, element] : kSections) {
        std::string children;
        for (const auto& array : arrays) {
            if (array.section != section) {
                continue;
            }
            ordered.push_back(&array);
            children += fmt::format(
                "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" "
                "format=\"appended\" offset=\"{}\"/>\n",
                vtk_name(array.spec.type), xml_attribute(array.spec.name), array.spec.components,
                offset);
            offset += sizeof(std::uint64_t) + byte_count(array);
        }
        xml += children.empty() ? fmt::format("      <{}/>\n", element)
                                : fmt::format("      <{0}>\n{1}      </{0}>\n", element, children);
    }
    xml +=
        "    </Piece>\n"
        "  </PolyData>\n"
        "  <AppendedData encoding=\"raw\">\n"
        "   _";

    StagedFile out(path, "partial", kOutputBuffer);
    out.write(xml);
    for (const AppendedArray* array : ordered) {
        const std::uint64_t bytes = byte_count(*array);
        out.write(&bytes, sizeof bytes);
        const std::uint64_t start = out.bytes_written();
        array->write_bytes(out);
        // A short or long array would shift every later offset and corrupt the whole file.
        if (out.bytes_written() - start != bytes) {
            throw IoError(fmt::format("array '{}' of '{}' gave {} bytes, expected {}",
                                      array->spec.name, path.string(), out.bytes_written() - start,
                                      bytes));
        }
    }
    out.write(
        std::string_view("\n"
                         "  </AppendedData>\n"
                         "</VTKFile>\n"));
    out.commit();
}

void write_int64_sequence(StagedFile& out, std::int64_t first, std::int64_t step,
                          std::uint64_t count) {
    std::array<std::int64_t, 8192> chunk{};
    std::int64_t next = first;
    while (count > 0) {
        const std::size_t n = std::min<std::uint64_t>(count, chunk.size());
        for (std::size_t i = 0; i < n; ++i) {
            chunk[i] = next;
            next += step;
        }
        out.write(chunk.data(), n * sizeof(std::int64_t));
        count -= n;
    }
}

}  // namespace granary::vtk_xml
