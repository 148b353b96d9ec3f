#include "filters/render/continuum_overlay.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <map>
#include <optional>

#include "core/error.h"
#include "core/log.h"
#include "filters/continuum/contour.h"
#include "filters/continuum/grid_slice.h"
#include "filters/continuum/isosurface.h"
#include "filters/render/store_scene.h"
#include "filters/render/store_view.h"
#include "formats/vdb/vdb_file.h"
#include "formats/vtk_xml/vtp_polyline_reader.h"
#include "scene/colormap.h"

namespace granary::filters {
namespace {

// Contour lines: dark on any colour map; iso-surfaces: one light colour each, in turn.
constexpr glm::vec3 kContourColor{0.04f, 0.04f, 0.04f};
constexpr std::array<glm::vec3, 4> kSurfaceColors{
    {{0.85f, 0.62f, 0.38f}, {0.55f, 0.75f, 0.45f}, {0.7f, 0.6f, 0.85f}, {0.9f, 0.85f, 0.5f}}};

std::vector<std::string_view> split_on(std::string_view text, char sep) {
    std::vector<std::string_view> out;
    std::size_t start = 0;
    while (true) {
        const auto end = text.find(sep, start);
        out.push_back(text.substr(start, end == std::string_view::npos ? end : end - start));
        if (end == std::string_view::npos) {
            return out;
        }
        start = end + 1;
    }
}

template <typename T>
T number(std::string_view word, std::string_view what, std::string_view text) {
    T value{};
    const auto [end, ec] = std::from_chars(word.data(), word.data() + word.size(), value);
    if (ec != std::errc{} || end != word.data() + word.size() || word.empty()) {
        throw ValueError(fmt::format("{} '{}': '{}' is not a number", what, text, word));
    }
    return value;
}

std::array<double, 3> triple(std::string_view word, std::string_view what, std::string_view text) {
    const auto parts = split_on(word, ',');
    if (parts.size() != 3) {
        throw ValueError(fmt::format("{} '{}': '{}' is not three numbers X,Y,Z", what, text, word));
    }
    return {number<double>(parts[0], what, text), number<double>(parts[1], what, text),
            number<double>(parts[2], what, text)};
}

// "FIELD:REST" into the field and the rest; both must be there.
std::pair<std::string, std::string_view> field_and_rest(std::string_view text,
                                                        std::string_view what,
                                                        std::string_view form) {
    const auto colon = text.find(':');
    if (colon == std::string_view::npos || colon == 0 || colon + 1 == text.size()) {
        throw ValueError(fmt::format("{} '{}': expected {}", what, text, form));
    }
    return {std::string(text.substr(0, colon)), text.substr(colon + 1)};
}

render::TubeSet tubes_of(std::string name, const continuum::Polylines& lines, float radius) {
    render::TubeSet t;
    t.name = std::move(name);
    t.radius = radius;
    t.points.reserve(lines.points.size());
    for (const auto& p : lines.points) {
        t.points.emplace_back(p[0], p[1], p[2]);
    }
    t.line_starts = lines.line_starts;
    if (t.points.empty()) {
        t.line_starts.clear();
    }
    return t;
}

render::TriangleMesh slice_mesh(const std::string& name, const continuum::SliceMesh& slice,
                                const OverlayOptions& o) {
    render::TriangleMesh m;
    m.name = name;
    m.vertices.reserve(slice.vertices.size());
    for (const auto& v : slice.vertices) {
        m.vertices.emplace_back(v[0], v[1], v[2]);
    }
    for (const auto& t : slice.triangles) {
        m.triangles.emplace_back(t[0], t[1], t[2]);
    }
    m.vertex_scalar = slice.values;
    const auto range = o.slice_range.value_or(finite_range(slice.values));
    m.coloring.mapping = {o.slice_colormap, range.first, range.second};
    return m;
}

render::TriangleMesh surface_mesh(const std::string& name, const continuum::SurfaceMesh& s,
                                  const glm::vec3& color) {
    render::TriangleMesh m;
    m.name = name;
    m.vertices.reserve(s.vertices.size());
    for (const auto& v : s.vertices) {
        m.vertices.emplace_back(v[0], v[1], v[2]);
    }
    for (const auto& t : s.triangles) {
        m.triangles.emplace_back(t[0], t[1], t[2]);
    }
    m.coloring.color = color;
    return m;
}

// The grids the options name, each read once.
class GridCache {
  public:
    explicit GridCache(std::string file) : file_(std::move(file)) {}
    const grid::VoxelGrid& get(const std::string& field, std::string_view option) {
        if (file_.empty()) {
            throw ValueError(fmt::format("{} {} needs --grid FILE.vdb", option, field));
        }
        auto it = grids_.find(field);
        if (it == grids_.end()) {
            it = grids_.emplace(field, grid::read_vdb_grid(file_, field)).first;
        }
        return it->second;
    }
    [[nodiscard]] std::optional<double> voxel_size() const {
        if (grids_.empty()) {
            return std::nullopt;
        }
        return grids_.begin()->second.voxel_size();
    }

  private:
    std::string file_;
    std::map<std::string, grid::VoxelGrid> grids_;
};

// The streamlines' colouring array: the one asked for, else "speed", else the first.
std::string streamline_array(const OverlayOptions& o) {
    if (!o.streamlines_color_by.empty()) {
        return o.streamlines_color_by;
    }
    const auto names = vtk_xml::read_vtp_polylines(o.streamlines).point_arrays;
    if (std::find(names.begin(), names.end(), "speed") != names.end()) {
        return "speed";
    }
    return names.empty() ? "" : names.front();
}

render::TubeSet streamline_tubes(const OverlayOptions& o, float radius) {
    const auto array = streamline_array(o);
    const auto lines = vtk_xml::read_vtp_polylines(o.streamlines, array);
    return polyline_tubes(lines, "streamlines", radius);
}

}  // namespace

SliceRequest parse_slice(std::string_view text, std::string_view what) {
    const auto [field, rest] = field_and_rest(text, what, "FIELD:X,Y,Z:NX,NY,NZ");
    const auto parts = split_on(rest, ':');
    if (parts.size() != 2) {
        throw ValueError(fmt::format("{} '{}': expected FIELD:X,Y,Z:NX,NY,NZ", what, text));
    }
    SliceRequest r;
    r.field = field;
    r.origin = triple(parts[0], what, text);
    r.normal = triple(parts[1], what, text);
    if (r.normal[0] == 0.0 && r.normal[1] == 0.0 && r.normal[2] == 0.0) {
        throw ValueError(fmt::format("{} '{}': the normal is zero", what, text));
    }
    return r;
}

ContourRequest parse_contours(std::string_view text, std::string_view what) {
    const auto [field, rest] = field_and_rest(text, what, "FIELD:V1,V2,...");
    ContourRequest r;
    r.field = field;
    for (const auto word : split_on(rest, ',')) {
        r.levels.push_back(number<float>(word, what, text));
    }
    return r;
}

IsosurfaceRequest parse_isosurface(std::string_view text, std::string_view what) {
    const auto [field, rest] = field_and_rest(text, what, "FIELD:VALUE");
    return {field, number<float>(rest, what, text)};
}

ContinuumOverlay::ContinuumOverlay(const OverlayOptions& o) {
    (void)render::ColorMap::named(o.slice_colormap);  // a bad name fails before any work
    GridCache grids(o.grid_file);
    std::vector<continuum::SliceMesh> slices;
    for (const auto& s : o.slices) {
        slices.push_back(continuum::slice_grid(grids.get(s.field, "--slice"), s.origin, s.normal));
        if (slices.back().triangles.empty()) {
            log::warn("--slice {}: the plane misses the grid's active voxels", s.field);
        }
        meshes_.push_back(slice_mesh("slice " + s.field, slices.back(), o));
    }
    slice_count_ = o.slices.size();
    for (const auto& c : o.contours) {
        (void)grids.get(c.field, "--contours");
    }
    const float radius = o.tube_radius > 0.0f ? o.tube_radius
                         : grids.voxel_size() ? static_cast<float>(*grids.voxel_size() / 4.0)
                                              : 0.0f;
    if (!o.contours.empty() && o.slices.empty()) {
        throw ValueError("--contours draws on the slices: give at least one --slice");
    }
    for (const auto& c : o.contours) {
        for (std::size_t k = 0; k < o.slices.size(); ++k) {
            const auto& s = o.slices[k];
            // The contour field on the same plane (the slice's own field needs no second cut).
            const auto cut = c.field == s.field ? slices[k]
                                                : continuum::slice_grid(grids.get(c.field, ""),
                                                                        s.origin, s.normal);
            auto tubes =
                tubes_of("contours " + c.field, continuum::contour_slice(cut, c.levels), radius);
            tubes.coloring.color = kContourColor;
            contour_lines_ += tubes.line_count();
            tubes_.push_back(std::move(tubes));
        }
    }
    for (std::size_t k = 0; k < o.isosurfaces.size(); ++k) {
        const auto& r = o.isosurfaces[k];
        const auto surface = continuum::isosurface(grids.get(r.field, "--isosurface"), r.value);
        surface_triangles_ += surface.triangles.size();
        meshes_.push_back(surface_mesh(fmt::format("isosurface {} = {}", r.field, r.value), surface,
                                       kSurfaceColors[k % kSurfaceColors.size()]));
    }
    if (!o.streamlines.empty()) {
        streamline_radius_from_scene_ = radius <= 0.0f;
        tubes_.push_back(streamline_tubes(o, radius > 0.0f ? radius : 1.0f));
        streamlines_ = tubes_.back().line_count();
    }
}

void ContinuumOverlay::add_to(render::Scene& scene) const {
    const float diagonal = scene.bounds().diagonal();
    scene.meshes.insert(scene.meshes.end(), meshes_.begin(), meshes_.end());
    for (const auto& t : tubes_) {
        scene.tubes.push_back(t);
        if (streamline_radius_from_scene_ && t.name == "streamlines") {
            scene.tubes.back().radius = diagonal > 0.0f ? 0.002f * diagonal : 0.001f;
        }
    }
}

}  // namespace granary::filters
