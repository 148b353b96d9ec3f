#include "formats/vtk_xml/pvd_writer.h"

#include <fmt/format.h>

#include <cmath>

#include "core/error.h"
#include "core/staged_file.h"
#include "formats/vtk_xml/xml_text.h"

namespace fs = std::filesystem;

namespace granary::vtk_xml {
namespace {

// ParaView resolves entries against the .pvd's folder, so relative names keep a run movable.
std::string entry_file(const fs::path& pvd, const fs::path& file) {
    if (!file.is_absolute()) {
        return file.generic_string();
    }
    const fs::path folder = fs::absolute(pvd).parent_path();
    const fs::path relative = file.lexically_normal().lexically_relative(folder.lexically_normal());
    return relative.empty() ? file.generic_string() : relative.generic_string();
}

}  // namespace

void write_pvd(const fs::path& path, const std::vector<PvdEntry>& entries) {
    std::string xml = fmt::format(
        "<?xml version=\"1.0\"?>\n"
        "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"{}\">\n"
        "  <Collection>\n",
        native_byte_order());
    for (std::size_t i = 0; i < entries.size(); ++i) {
        const PvdEntry& entry = entries[i];
        if (!std::isfinite(entry.timestep)) {
            throw ValueError(
                fmt::format("entry {} of '{}' has time {}", i, path.string(), entry.timestep));
        }
        if (entry.file.empty()) {
            throw ValueError(fmt::format("entry {} of '{}' names no file", i, path.string()));
        }
        // fmt's shortest form reads back to the same double.
        xml += fmt::format("    <DataSet timestep=\"{}\" part=\"{}\" file=\"{}\"/>\n",
                           entry.timestep, entry.part, xml_attribute(entry_file(path, entry.file)));
    }
    xml +=
        "  </Collection>\n"
        "</VTKFile>\n";
    StagedFile out(path, "partial", xml.size());
    out.write(xml);
    out.commit();
}

}  // namespace granary::vtk_xml
