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

constexpr std::string_view kAppendedOpening =
    "  <AppendedData encoding=\"raw\">\n"
    "   _";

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

// The <Piece> element with its sections and their DataArray declarations.
std::string piece_xml(const PieceCounts& counts, std::span<const ArrayEntry> arrays,
                      const AppendedLayout& layout) {
    std::string xml = fmt::format(
        "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" "
        "NumberOfStrips=\"0\" NumberOfPolys=\"{}\">\n",
        counts.points, counts.verts, counts.lines, counts.polys);
    for (const auto& [section, element] : kSections) {
        std::string children;
        for (const std::size_t i : layout.order) {
            const ArrayEntry& array = arrays[i];
            if (array.section != section) {
                continue;
            }
            children += fmt::format(
                "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" "
                "format=\"appended\" offset=\"{}\"/>\n",
                vtk_name(array.spec.type), xml_attribute(array.spec.name), array.spec.components,
                layout.offsets[i]);
        }
        xml += children.empty() ? fmt::format("      <{}/>\n", element)
                                : fmt::format("      <{0}>\n{1}      </{0}>\n", element, children);
    }
    xml += "    </Piece>\n";
    return xml;
}

}  // namespace

std::uint64_t byte_count(const ArrayEntry& array) {
    return array.value_count * size_of(array.spec.type);
}

AppendedLayout lay_out(std::span<const ArrayEntry> arrays) {
    AppendedLayout layout;
    layout.offsets.assign(arrays.size(), 0);
    std::uint64_t offset = 0;
    for (const auto& tag : kSections) {
        for (std::size_t i = 0; i < arrays.size(); ++i) {
            if (arrays[i].section != tag.section) {
                continue;
            }
            layout.order.push_back(i);
            layout.offsets[i] = offset;
            // Every array in the raw block is preceded by its byte count as a UInt64.
            offset += sizeof(std::uint64_t) + byte_count(arrays[i]);
        }
    }
    return layout;
}

void check_field_data(const std::filesystem::path& path, const FieldArray& field) {
    if (!std::all_of(field.values.begin(), field.values.end(),
                     [](double v) { return std::isfinite(v); })) {
        throw ValueError(fmt::format("field data '{}' of '{}' holds a value that is not finite",
                                     field.name, path.string()));
    }
}

std::string polydata_header(const std::filesystem::path& path, const PieceCounts& counts,
                            const std::vector<FieldArray>& field_data,
                            std::span<const ArrayEntry> arrays, const AppendedLayout& layout,
                            std::size_t padded_size) {
    for (const auto& field : field_data) {
        check_field_data(path, field);
    }
    std::string xml = fmt::format(
        "<?xml version=\"1.0\"?>\n"
        "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"{}\" header_type=\"UInt64\">\n"
        "  <PolyData>\n",
        native_byte_order());
    xml += field_data_xml(field_data);
    xml += piece_xml(counts, arrays, layout);
    xml += "  </PolyData>\n";
    if (padded_size > 0) {
        const std::size_t unpadded = xml.size() + kAppendedOpening.size();
        if (unpadded > padded_size) {
            throw ValueError(fmt::format("the header of '{}' needs {} bytes, {} were reserved",
                                         path.string(), unpadded, padded_size));
        }
        // Whitespace between elements: VTK's parser skips it.
        xml.append(padded_size - unpadded, ' ');
    }
    xml += kAppendedOpening;
    return xml;
}

std::string_view polydata_footer() {
    return "\n"
           "  </AppendedData>\n"
           "</VTKFile>\n";
}

void write_polydata_document(const std::filesystem::path& path, const PieceCounts& counts,
                             const std::vector<FieldArray>& field_data,
                             const std::vector<AppendedArray>& arrays) {
    std::vector<ArrayEntry> entries;
    entries.reserve(arrays.size());
    for (const auto& array : arrays) {
        entries.push_back(array.entry);
    }
    const AppendedLayout layout = lay_out(entries);
    StagedFile out(path, "partial", kOutputBuffer);
    out.write(polydata_header(path, counts, field_data, entries, layout));
    for (const std::size_t i : layout.order) {
        const std::uint64_t bytes = byte_count(entries[i]);
        out.write(&bytes, sizeof bytes);
        const std::uint64_t start = out.bytes_written();
        arrays[i].write_bytes(out);
        // A short or long array would shift every later offset and corrupt the whole file.
        if (out.bytes_written() - start != bytes) {
            throw IoError(fmt::format("array '{}' of '{}' gave {} bytes, expected {}",
                                      entries[i].spec.name, path.string(),
                                      out.bytes_written() - start, bytes));
        }
    }
    out.write(polydata_footer());
    out.commit();
}

void write_int64_sequence(const std::function<void(std::span<const std::int64_t>)>& put,
                          std::int64_t first, std::int64_t step, std::uint64_t count) {
    std::array<std::int64_t, 8192> chunk{};
    std::int64_t next = first;
    while (count > 0) {
        const std::size_t n = std::min<std::uint64_t>(count, chunk.size());
        for (std::size_t i = 0; i < n; ++i) {
            chunk[i] = next;
            next += step;
        }
        put(std::span(chunk).first(n));
        count -= n;
    }
}

void write_int64_sequence(StagedFile& out, std::int64_t first, std::int64_t step,
                          std::uint64_t count) {
    write_int64_sequence(
        [&out](std::span<const std::int64_t> v) { out.write(v.data(), v.size_bytes()); }, first,
        step, count);
}

}  // namespace granary::vtk_xml
