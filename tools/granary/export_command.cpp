// `granary export`: store steps as VTK XML files for ParaView — particles as points with every
// attribute and their IDs, surfaces (parts with surface elements) as triangle meshes with their
// variables; one step as .vtp files, or every step as a .pvd collection.
#include <fmt/format.h>

#include <memory>

#include "core/error.h"
#include "core/log.h"
#include "core/progress.h"
#include "filters/surfaces/triangulate.h"
#include "formats/store/store_reader.h"
#include "formats/vtk_xml/polydata_files.h"
#include "formats/vtk_xml/pvd_writer.h"
#include "tools/granary/command_table.h"

namespace granary::cli {
namespace {

struct ExportRequest {
    std::string store;
    std::optional<std::size_t> step;
    bool all = false;
    std::string output;
    std::string surfaces = "on";
    bool quiet = false;
};

std::string safe_name(const std::string& name) {
    std::string out;
    for (const char c : name) {
        out += std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '-' ? c : '_';
    }
    return out.empty() ? "part" : out;
}

void write_particles(const store::Store& s, std::size_t step, const std::filesystem::path& path) {
    const auto p = s.read_step(step);
    const auto names = s.attribute_names({});
    std::vector<vtk_xml::NamedArray> arrays = {vtk_xml::NamedArray::of("id", p.ids)};
    for (std::size_t a = 0; a < names.size(); ++a) {
        arrays.push_back(vtk_xml::NamedArray::of(names[a], p.attributes[a],
                                                 s.manifest().attribute(names[a])->components));
    }
    vtk_xml::write_points_vtp(path, p.position, arrays);
}

// Writes each part with surface elements; returns (part index, file) of those written.
std::vector<std::pair<int, std::filesystem::path>> write_surfaces(
    const store::Store& s, std::size_t step, const std::filesystem::path& folder,
    const std::string& prefix, const std::string& suffix, bool warn) {
    std::vector<std::pair<int, std::filesystem::path>> written;
    const auto parts = s.read_parts(step);
    const auto& variables = s.manifest().part_variables;
    for (std::size_t k = 0; k < parts.size(); ++k) {
        const auto& part = parts[k];
        const auto surface = filters::triangulate(part);
        for (const auto& [type, count] : surface.skipped) {
            if (warn) {
                log::warn("part {} '{}': {} {} elements have no surface and are not exported",
                          part.number, part.name, count, type);
            }
        }
        if (surface.triangles.empty()) {
            continue;
        }
        std::vector<vtk_xml::NamedArray> point_data;
        std::vector<vtk_xml::NamedArray> cell_data;
        std::vector<std::vector<float>> per_triangle;
        per_triangle.reserve(variables.size());
        const auto nodes = part.xyz.size() / 3;
        for (std::size_t v = 0; v < variables.size() && v < part.values.size(); ++v) {
            const auto& values = part.values[v];
            const auto nc = static_cast<std::size_t>(variables[v].components);
            if (values.empty()) {
                continue;
            }
            if (!variables[v].per_element) {
                if (values.size() == nodes * nc) {
                    point_data.push_back(vtk_xml::NamedArray::of(variables[v].name, values,
                                                                 variables[v].components));
                }
                continue;
            }
            auto& expanded = per_triangle.emplace_back();
            for (const auto e : surface.element) {
                if ((e + 1) * nc > values.size()) {
                    throw FormatError(s.path().string(), std::nullopt, std::nullopt,
                                      fmt::format("part '{}' variable '{}' has too few values",
                                                  part.name, variables[v].name));
                }
                expanded.insert(expanded.end(), values.begin() + e * nc,
                                values.begin() + (e + 1) * nc);
            }
            cell_data.push_back(
                vtk_xml::NamedArray::of(variables[v].name, expanded, variables[v].components));
        }
        const auto file = folder / fmt::format("{}{}{}.vtp", prefix, safe_name(part.name), suffix);
        vtk_xml::write_triangles_vtp(file, part.xyz, surface.triangles, point_data, cell_data);
        written.emplace_back(static_cast<int>(k) + 1, file);
    }
    return written;
}

}  // namespace

Action setup_export(CLI::App& app) {
    auto r = std::make_shared<ExportRequest>();
    app.add_option("store", r->store, "The Granary store")->required();
    auto* step = app.add_option("--step", r->step, "The step to export (-o out.vtp)");
    auto* all = app.add_flag("--all", r->all, "Every step (-o out.pvd, files in a folder beside)");
    step->excludes(all);
    app.add_option("-o,--output", r->output, "out.vtp with --step, out.pvd with --all")->required();
    app.add_option("--surfaces", r->surfaces, "Export the parts' surfaces too")
        ->check(CLI::IsMember({"on", "off"}))
        ->capture_default_str();
    app.add_flag("--quiet", r->quiet, "No progress bar and no summary");
    return [r]() {
        const auto s = store::Store::open(r->store);
        const std::filesystem::path out = r->output;
        const bool surfaces = r->surfaces == "on";
        if (!r->step && !r->all) {
            throw ValueError("choose --step N or --all");
        }
        if (r->step) {
            if (out.extension() != ".vtp") {
                throw ValueError(fmt::format("-o '{}': one step is written as .vtp", r->output));
            }
            write_particles(s, *r->step, out);
            std::size_t parts = 0;
            if (surfaces) {
                parts = write_surfaces(s, *r->step, out.parent_path(), out.stem().string() + "_",
                                       "", !r->quiet)
                            .size();
            }
            if (!r->quiet) {
                fmt::print("{}: step {} ({} particles), {} surface files beside it\n", r->output,
                           *r->step, s.manifest().steps.at(*r->step).particles, parts);
            }
            return kOk;
        }
        if (out.extension() != ".pvd") {
            throw ValueError(fmt::format("-o '{}': every step is written as a .pvd", r->output));
        }
        const auto folder = out.parent_path() / out.stem();
        std::filesystem::create_directories(folder);
        std::vector<vtk_xml::PvdEntry> entries;
        ProgressBar bar("export", s.step_count(), !r->quiet);
        for (std::size_t i = 0; i < s.step_count(); ++i) {
            const double t = s.manifest().steps[i].time;
            const auto particles = folder / fmt::format("particles_{:06}.vtp", i);
            write_particles(s, i, particles);
            entries.push_back({t, 0, particles});
            if (surfaces) {
                for (const auto& [part, file] : write_surfaces(
                         s, i, folder, "", fmt::format("_{:06}", i), i == 0 && !r->quiet)) {
                    entries.push_back({t, part, file});
                }
            }
            bar.advance();
        }
        vtk_xml::write_pvd(out, entries);
        bar.finish();
        if (!r->quiet) {
            fmt::print("{}: {} steps, {} files in {}\n", r->output, s.step_count(), entries.size(),
                       folder.string());
        }
        return kOk;
    };
}

}  // namespace granary::cli
