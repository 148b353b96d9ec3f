#include "filters/render/store_view.h"

#include <algorithm>
#include <limits>
#include <vector>

#include "filters/store_attributes.h"
#include "scene/colormap.h"

namespace granary::filters {
namespace {

bool store_has(const store::Store& store, const std::string& name) {
    const auto names = store.attribute_names({});
    return std::find(names.begin(), names.end(), name) != names.end();
}

// The attribute that colours the particles when the options leave it to us or say "type".
std::string resolve_color_by(const store::Store& store, const std::string& asked) {
    if (asked.empty()) {
        return attribute_with_role(store, convert::AttributeRole::velocity).value_or("");
    }
    if (asked == "type") {
        for (const char* alias : {"type", "material", "particle_type", "species"}) {
            if (store_has(store, alias)) {
                return alias;
            }
        }
        return attribute_with_role(store, convert::AttributeRole::kind).value_or(asked);
    }
    return asked;
}

// One range over every step, so that the frames of a sequence can be compared.
std::pair<float, float> range_over_steps(const store::Store& store, const std::string& name,
                                         std::size_t first, std::size_t last) {
    float lo = std::numeric_limits<float>::infinity();
    float hi = -lo;
    for (std::size_t s = first; s <= last; ++s) {
        const auto p = store.read_step(s, {name});
        const auto range = finite_range(particle_scalar(store, p, {name}, name));
        lo = std::min(lo, range.first);
        hi = std::max(hi, range.second);
    }
    return {lo, hi};
}

}  // namespace

render::Camera default_camera(const render::Bounds& bounds, int width, int height) {
    render::Camera c;
    c.look_at = bounds.empty() ? glm::vec3(0.0f) : bounds.center();
    c.eye = c.look_at + glm::vec3(-0.55f, -1.0f, 0.6f);
    c.up = {0.0f, 0.0f, 1.0f};
    return render::fit_camera(c, bounds, width, height);
}

render::Camera choose_camera(const std::string& camera_file, const render::Bounds& bounds,
                             int width, int height) {
    render::Camera camera;
    if (camera_file.empty()) {
        camera = default_camera(bounds, width, height);
    } else {
        camera = render::read_camera_file(camera_file);
        if (camera.auto_fit) {
            camera = render::fit_camera(camera, bounds, width, height);
        }
    }
    camera.auto_fit = false;
    return camera;
}

float half_median_particle_radius(const render::Scene& scene) {
    if (scene.particles.empty() || scene.particles[0].spheres.empty()) {
        return 0.0f;
    }
    std::vector<float> radii;
    radii.reserve(scene.particles[0].size());
    for (const auto& sphere : scene.particles[0].spheres) {
        radii.push_back(sphere.w);
    }
    const auto middle = radii.begin() + static_cast<std::ptrdiff_t>(radii.size() / 2);
    std::nth_element(radii.begin(), middle, radii.end());
    return 0.5f * *middle;
}

render::TubeSet polyline_tubes(const vtk_xml::Polylines& lines, std::string name, float radius) {
    render::TubeSet tubes;
    tubes.name = std::move(name);
    tubes.radius = radius;
    tubes.points.resize(lines.xyz.size() / 3);
    for (std::size_t i = 0; i < tubes.points.size(); ++i) {
        tubes.points[i] = {lines.xyz[3 * i], lines.xyz[3 * i + 1], lines.xyz[3 * i + 2]};
    }
    tubes.line_starts = lines.line_starts;
    if (!lines.values.empty()) {
        tubes.coloring.scalar = lines.values;
        const auto range = finite_range(lines.values);
        tubes.coloring.mapping = {"plasma", range.first, range.second};
    } else {
        tubes.coloring.color = {0.9f, 0.25f, 0.1f};
    }
    return tubes;
}

render::TubeSet pathline_tubes(const vtk_xml::Polylines& lines, const render::Scene& scene,
                               float radius) {
    if (radius <= 0.0f) {
        radius = half_median_particle_radius(scene);
    }
    return polyline_tubes(lines, "pathlines",
                          radius > 0.0f ? radius : 0.002f * scene.bounds().diagonal());
}

StoreView::StoreView(const store::Store& store, const ViewOptions& options, std::size_t first,
                     std::size_t last)
    : store_(store), tube_radius_(options.tube_radius) {
    (void)render::ColorMap::named(options.colormap);  // a bad name fails before any work
    request_.color_by = resolve_color_by(store, options.color_by);
    request_.colormap = options.colormap;
    request_.opacity_by = options.opacity_by;
    request_.opacity_range = options.opacity_range;
    request_.opacity_lo = options.opacity_lo;
    request_.opacity_hi = options.opacity_hi;
    request_.surfaces = options.surfaces;
    request_.surface_opacity = options.surface_opacity;
    request_.radius = options.radius;
    request_.color_range = options.color_range;
    if (!request_.color_range && !request_.color_by.empty()) {
        request_.color_range = range_over_steps(store, request_.color_by, first, last);
    }
    if (!options.pathlines.empty()) {
        lines_ = vtk_xml::read_vtp_polylines(options.pathlines, options.pathlines_color_by);
    }
}

render::Scene StoreView::scene(std::size_t step) const {
    auto request = request_;
    request.step = step;
    auto scene = scene_from_store(store_, request);
    if (lines_) {
        scene.tubes.push_back(pathline_tubes(*lines_, scene, tube_radius_));
    }
    return scene;
}

}  // namespace granary::filters
