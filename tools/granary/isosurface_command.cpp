// `granary isosurface`: the surface where a grid of a .vdb file takes a value, as a triangle mesh
// for ParaView (.vtp) or Blender and MeshLab (.obj) (docs/continuum-geometry.md).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/error.h"
#include "core/progress.h"
#include "filters/continuum/isosurface.h"
#include "filters/continuum/surface_measures.h"
#include "formats/mesh/obj_writer.h"
#include "formats/vdb/vdb_file.h"
#include "formats/vtk_xml/polydata_files.h"
#include "tools/granary/command_table.h"

namespace granary::cli {
namespace {

struct IsosurfaceOptions {
    std::string grid_file;
    std::string field;
    std::optional<float> value;
    double adaptivity = 0.0;
    std::string output;
    bool json = false;
    bool quiet = false;
};

enum class MeshFormat { vtp, obj };

MeshFormat output_format(const std::string& output) {
    const auto ext = std::filesystem::path(output).extension();
    if (ext == ".vtp") {
        return MeshFormat::vtp;
    }
    if (ext == ".obj") {
        return MeshFormat::obj;
    }
    throw ValueError(fmt::format("-o '{}': write .vtp (ParaView) or .obj", output));
}

// The grid to mesh: --field, or the file's first grid. An unknown name lists what is there.
std::string chosen_field(const IsosurfaceOptions& o) {
    const auto grids = grid::list_vdb(o.grid_file);
    if (grids.empty()) {
        throw ValueError(fmt::format("'{}' holds no grids", o.grid_file));
    }
    if (o.field.empty()) {
        return grids.front().name;
    }
    const bool found = std::any_of(grids.begin(), grids.end(),
                                   [&](const grid::GridInfo& g) { return g.name == o.field; });
    if (!found) {
        std::string names;
        for (const auto& g : grids) {
            names += fmt::format("{}{} ({})", names.empty() ? "" : ", ", g.name, g.value_type);
        }
        throw ValueError(fmt::format("--field '{}': '{}' has no such grid; it holds {}", o.field,
                                     o.grid_file, names));
    }
    return o.field;
}

// Without --value: half the field's largest value (a vector grid's largest magnitude), the
// middle of a blob that rises from the background 0.
float default_value(const grid::VoxelGrid& g) {
    double largest = 0.0;
    for (std::size_t v = 0; v < g.values.size(); v += static_cast<std::size_t>(g.components)) {
        double square = 0.0;
        for (int c = 0; c < g.components; ++c) {
            square += static_cast<double>(g.values[v + c]) * g.values[v + c];
        }
        largest = std::max(largest, g.components == 1 ? g.values[v] : std::sqrt(square));
    }
    return static_cast<float>(0.5 * largest);
}

void write_mesh(const std::string& output, MeshFormat format, const continuum::SurfaceMesh& m) {
    static_assert(sizeof(std::array<float, 3>) == 3 * sizeof(float));
    static_assert(sizeof(std::array<std::uint32_t, 3>) == 3 * sizeof(std::uint32_t));
    if (format == MeshFormat::obj) {
        mesh::write_obj(output, m.vertices, m.normals, m.triangles);
        return;
    }
    const std::span<const float> xyz(m.vertices.data()->data(), 3 * m.vertices.size());
    const std::span<const float> normals(m.normals.data()->data(), 3 * m.normals.size());
    const std::span<const std::uint32_t> triangles(m.triangles.data()->data(),
                                                   3 * m.triangles.size());
    vtk_xml::write_triangles_vtp(output, xyz, triangles,
                                 {vtk_xml::NamedArray::of("Normals", normals, 3)});
}

struct Summary {
    std::string field;
    float value = 0.0f;
    continuum::SurfaceMesh mesh;
    double mesh_seconds = 0.0;
    double total_seconds = 0.0;
};

void print_summary(const IsosurfaceOptions& o, const Summary& s) {
    const double area = continuum::surface_area(s.mesh);
    const auto volume = continuum::enclosed_volume(s.mesh);
    if (o.json) {
        fmt::print("{}\n", nlohmann::json{{"output", o.output},
                                          {"field", s.field},
                                          {"value", s.value},
                                          {"adaptivity", o.adaptivity},
                                          {"vertices", s.mesh.vertices.size()},
                                          {"triangles", s.mesh.triangles.size()},
                                          {"area", area},
                                          {"closed", volume.has_value()},
                                          {"enclosed_volume", volume ? nlohmann::json(*volume)
                                                                     : nlohmann::json(nullptr)},
                                          {"mesh_seconds", s.mesh_seconds},
                                          {"seconds", s.total_seconds}}
                               .dump(2));
    } else if (!o.quiet) {
        fmt::print("{}: {} = {}, {} triangles, {} vertices, area {:.6g}{}, {:.3f} s\n", o.output,
                   s.field, s.value, s.mesh.triangles.size(), s.mesh.vertices.size(), area,
                   volume ? fmt::format(", closed, enclosing {:.6g}", *volume) : ", open",
                   s.total_seconds);
    }
}

int run_isosurface(const IsosurfaceOptions& o) {
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    const MeshFormat format = output_format(o.output);
    ProgressBar progress("isosurface", 3, !o.quiet && !o.json);
    Summary s;
    s.field = chosen_field(o);
    const auto g = grid::read_vdb_grid(o.grid_file, s.field);
    progress.advance();
    s.value = o.value ? *o.value : default_value(g);
    const auto mesh_start = Clock::now();
    s.mesh = continuum::isosurface(g, s.value, o.adaptivity);
    s.mesh_seconds = std::chrono::duration<double>(Clock::now() - mesh_start).count();
    progress.advance();
    write_mesh(o.output, format, s.mesh);
    progress.advance();
    progress.finish();
    s.total_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    print_summary(o, s);
    return kOk;
}

}  // namespace

Action setup_isosurface(CLI::App& app) {
    auto o = std::make_shared<IsosurfaceOptions>();
    app.add_option("grid_file", o->grid_file, "The .vdb file (e.g. from granary grid)")->required();
    app.add_option("--field", o->field, "The grid to mesh (default: the file's first grid)");
    app.add_option("--value", o->value,
                   "The iso-value (default: half the field's largest value; a vector grid's "
                   "magnitude)");
    app.add_option("--adaptivity", o->adaptivity,
                   "0 to 1: merge flat regions into fewer triangles (default 0: none)")
        ->check(CLI::Range(0.0, 1.0));
    app.add_option("-o,--output", o->output, "surface.vtp (ParaView) or surface.obj")->required();
    app.add_flag("--json", o->json, "Print the summary as JSON");
    app.add_flag("--quiet", o->quiet, "No progress bar and no summary");
    return [o]() { return run_isosurface(*o); };
}

}  // namespace granary::cli
