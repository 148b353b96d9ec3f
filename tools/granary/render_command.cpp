// `granary render`: pictures of a store's steps through any backend of the registry, as EXR
// (colour, depth and particle IDs, for `granary compare`) or PNG (for people).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "backends/registry.h"
#include "core/error.h"
#include "core/progress.h"
#include "filters/render/continuum_overlay.h"
#include "filters/render/store_view.h"
#include "formats/image/exr_image.h"
#include "formats/image/png_image.h"
#include "scene/colorbar.h"
#include "tools/granary/cli_values.h"
#include "tools/granary/command_table.h"
#include "tools/granary/render_command.h"

namespace granary::cli {
namespace {

void write_image(const std::string& path, const render::Framebuffer& fb) {
    const auto ext = std::filesystem::path(path).extension();
    if (ext == ".exr") {
        image::write_exr(path, fb);
    } else {
        image::write_png(path, fb);
    }
}

// The options of the view as typed, parsed; the defaults are the view's to choose.
filters::ViewOptions view_options(const RenderRequest& r) {
    filters::ViewOptions o;
    o.color_by = r.color_by;
    o.colormap = r.colormap;
    if (!r.range.empty()) {
        o.color_range = parse_float_pair(r.range, "--range");
    }
    o.opacity_by = r.opacity_by;
    std::tie(o.opacity_lo, o.opacity_hi) = parse_float_pair(r.opacity, "--opacity");
    if (!r.opacity_range.empty()) {
        o.opacity_range = parse_float_pair(r.opacity_range, "--opacity-range");
    }
    o.surfaces = r.surfaces == "on";
    o.surface_opacity = r.surface_opacity;
    o.radius = r.radius;
    o.pathlines = r.pathlines;
    o.pathlines_color_by = r.pathlines_color_by;
    o.tube_radius = r.tube_radius;
    return o;
}

// The overlay options as typed, parsed (the grid's fields are checked when it is read).
filters::OverlayOptions overlay_options(const RenderRequest& r) {
    filters::OverlayOptions o;
    o.grid_file = r.grid;
    for (const auto& text : r.slices) {
        o.slices.push_back(filters::parse_slice(text));
    }
    for (const auto& text : r.contours) {
        o.contours.push_back(filters::parse_contours(text));
    }
    for (const auto& text : r.isosurfaces) {
        o.isosurfaces.push_back(filters::parse_isosurface(text));
    }
    o.streamlines = r.streamlines;
    o.streamlines_color_by = r.streamlines_color_by;
    o.slice_colormap = r.slice_colormap;
    if (!r.slice_range.empty()) {
        o.slice_range = parse_float_pair(r.slice_range, "--slice-range");
    }
    o.tube_radius = r.tube_radius;
    return o;
}

// The continuum overlay, when any of its options is given.
std::optional<filters::ContinuumOverlay> make_overlay(const RenderRequest& r) {
    const auto o = overlay_options(r);
    if (o.slices.empty() && o.contours.empty() && o.isosurfaces.empty() && o.streamlines.empty()) {
        if (!o.grid_file.empty()) {
            throw ValueError("--grid: give --slice, --contours or --isosurface to draw its fields");
        }
        return std::nullopt;
    }
    return std::optional<filters::ContinuumOverlay>(std::in_place, o);
}

render::RenderSettings render_settings(const RenderRequest& r) {
    render::RenderSettings settings;
    settings.width = r.width;
    settings.height = r.height;
    settings.mode = r.mode;
    settings.quality =
        r.quality == "reference" ? render::Quality::reference : render::Quality::interactive;
    settings.samples_per_pixel = r.samples;
    return settings;
}

// What the frames held, for the summary.
struct RenderTotals {
    nlohmann::json frames = nlohmann::json::array();
    double render_seconds = 0.0;
    std::size_t particles = 0;
    std::size_t surfaces = 0;
    std::string first_file;
};

std::string overlay_text(const filters::ContinuumOverlay* overlay) {
    if (overlay == nullptr) {
        return "";
    }
    return fmt::format(", {} slices, {} contour lines, {} iso-surface triangles, {} streamlines",
                       overlay->slice_count(), overlay->contour_line_count(),
                       overlay->isosurface_triangle_count(), overlay->streamline_count());
}

void print_summary(const RenderRequest& r, const filters::StoreView& view,
                   const filters::ContinuumOverlay* overlay, const RenderTotals& t) {
    if (r.json) {
        nlohmann::json summary{{"backend", r.backend},
                               {"width", r.width},
                               {"height", r.height},
                               {"quality", r.quality},
                               {"color_by", view.request().color_by},
                               {"frames", t.frames},
                               {"render_seconds", t.render_seconds}};
        if (overlay != nullptr) {
            summary["overlay"] = {{"slices", overlay->slice_count()},
                                  {"contour_lines", overlay->contour_line_count()},
                                  {"isosurface_triangles", overlay->isosurface_triangle_count()},
                                  {"streamlines", overlay->streamline_count()}};
        }
        fmt::print("{}\n", summary.dump(2));
    } else if (!r.quiet) {
        const auto n = t.frames.size();
        const auto paths = view.pathline_count();
        fmt::print(
            "{}: {} frame{} of {}×{} ({}, {}), {} particles, {} surfaces{}{}, {:.2f} s "
            "rendering\n",
            t.first_file, n, n == 1 ? "" : "s", r.width, r.height, r.backend, r.quality,
            t.particles, t.surfaces, paths > 0 ? fmt::format(", {} pathlines", paths) : "",
            overlay_text(overlay), t.render_seconds);
    }
}

}  // namespace

int run_render(const RenderRequest& r) {
    const std::filesystem::path out = r.output;
    if (out.extension() != ".png" && out.extension() != ".exr") {
        throw ValueError(fmt::format("-o '{}': write .png or .exr", r.output));
    }
    const auto store = store::Store::open(r.store);
    if (store.step_count() == 0) {
        throw ValueError(fmt::format("'{}' has no steps", r.store));
    }
    std::size_t first = r.step;
    std::size_t last = r.step;
    const bool sequence = !r.steps.empty();
    if (sequence) {
        std::tie(first, last) = parse_step_span(r.steps).within(store.step_count());
    } else if (r.step >= store.step_count()) {
        throw ValueError(fmt::format("--step {} is out of range: the store has {} steps", r.step,
                                     store.step_count()));
    }
    auto renderer = render::create_renderer(r.backend);
    const filters::StoreView view(store, view_options(r), first, last);
    const auto overlay = make_overlay(r);
    const auto& q = view.request();
    const auto settings = render_settings(r);

    std::optional<render::Camera> camera;
    ProgressBar bar("render", last - first + 1, sequence && !r.quiet && !r.json);
    RenderTotals totals;
    render::Framebuffer fb;
    for (std::size_t s = first; s <= last; ++s) {
        auto scene = view.scene(s);
        totals.surfaces = scene.meshes.size();
        if (overlay) {
            overlay->add_to(scene);
        }
        if (!camera) {  // fixed for the whole sequence: chosen on its first frame
            camera = filters::choose_camera(r.camera, scene.bounds(), r.width, r.height);
            if (!r.save_camera.empty()) {
                render::write_camera_file(r.save_camera, *camera);
            }
        }
        const auto start = std::chrono::steady_clock::now();
        renderer->set_scene(scene);
        renderer->render(*camera, settings, fb);
        totals.render_seconds +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (r.colorbar && q.color_range && !q.color_by.empty()) {
            render::draw_colorbar(fb, render::ColorMap::named(q.colormap), q.color_range->first,
                                  q.color_range->second, q.color_by);
        }
        const auto path = sequence ? sequence_path(r.output, s) : r.output;
        write_image(path, fb);
        totals.particles = scene.particles.empty() ? 0 : scene.particles[0].size();
        totals.frames.push_back({{"step", s}, {"file", path}, {"particles", totals.particles}});
        bar.advance();
    }
    bar.finish();
    totals.first_file = sequence ? sequence_path(r.output, first) + " …" : r.output;
    print_summary(r, view, overlay ? &*overlay : nullptr, totals);
    return kOk;
}

Action setup_render(CLI::App& app) {
    auto r = std::make_shared<RenderRequest>();
    app.add_option("store", r->store, "The Granary store")->required();
    auto* step = app.add_option("--step", r->step, "The step to render (default 0)");
    app.add_option("--steps", r->steps,
                   "A numbered sequence of steps FIRST:LAST: -o frame.png writes frame_0012.png…")
        ->excludes(step);
    app.add_option("--backend", r->backend,
                   "Renderer: embree (CPU ray tracer, reference images) or opengl (GPU sphere "
                   "impostors through headless EGL)")
        ->capture_default_str();
    app.add_option("--mode", r->mode,
                   "Backend mode: embree packets|single; opengl sprite (textured point "
                   "sprites), flat (exact shading, no depth correction) or exact (ray-cast "
                   "spheres with true depth, the default)");
    app.add_option("--quality", r->quality,
                   "interactive (one ray a pixel) or reference (antialiased, shadows, ambient "
                   "occlusion)")
        ->check(CLI::IsMember({"interactive", "reference"}));
    app.add_option("--samples", r->samples, "Samples per pixel at reference quality")
        ->check(CLI::PositiveNumber);
    app.add_option("--camera", r->camera, "Camera file (schemas/camera.schema.json)");
    app.add_option("--save-camera", r->save_camera, "Write the camera used to this file");
    app.add_option("--color-by", r->color_by,
                   "Attribute that colours the particles (a vector by its length; 'type' finds "
                   "type/material; default: velocity when the store has it)");
    app.add_option("--colormap", r->colormap, "viridis, plasma, coolwarm, turbo or greyscale");
    app.add_option("--range", r->range,
                   "Colour range LOW:HIGH (default: the range over the rendered steps)");
    app.add_option("--opacity-by", r->opacity_by,
                   "Attribute that sets opacity (ordered transparency)");
    app.add_option("--opacity-range", r->opacity_range,
                   "Attribute values LOW:HIGH of the opacity ramp (default: their range)");
    app.add_option("--opacity", r->opacity, "Opacity at the ramp's LOW:HIGH ends (default 0.1:1)");
    app.add_option("--surfaces", r->surfaces, "Draw the boundary surfaces: on or off")
        ->check(CLI::IsMember({"on", "off"}));
    app.add_option("--surface-opacity", r->surface_opacity, "Opacity of the surfaces (default 1)")
        ->check(CLI::Range(0.0f, 1.0f));
    app.add_option("--pathlines", r->pathlines, "Polylines to draw as tubes (paths.vtp)");
    app.add_option("--pathlines-color-by", r->pathlines_color_by,
                   "Point array of the pathlines that colours them (default: one colour)");
    app.add_option("--tube-radius", r->tube_radius,
                   "Tube radius (default: pathlines half the median particle radius; contours "
                   "and streamlines a quarter voxel of the grid)")
        ->check(CLI::PositiveNumber);
    app.add_option("--radius", r->radius,
                   "Particle radius when the store has no radius or diameter attribute")
        ->check(CLI::PositiveNumber);
    app.add_option("--grid", r->grid,
                   "Continuum grids (.vdb: coarse-grained or fluid fields) for --slice, "
                   "--contours and --isosurface");
    app.add_option("--slice", r->slices,
                   "FIELD:X,Y,Z:NX,NY,NZ: the grid's FIELD (a vector by its length) on the plane "
                   "through X,Y,Z with normal NX,NY,NZ, coloured by --slice-colormap "
                   "(repeatable)");
    app.add_option("--slice-colormap", r->slice_colormap,
                   "Colour map of the slices, each over its own range")
        ->capture_default_str();
    app.add_option("--slice-range", r->slice_range,
                   "Colour range LOW:HIGH of the slices (default: each slice's own range)");
    app.add_option("--contours", r->contours,
                   "FIELD:V1,V2,...: iso-lines of FIELD at these values on every slice, as tubes "
                   "(repeatable)");
    app.add_option("--isosurface", r->isosurfaces,
                   "FIELD:VALUE: the surface where FIELD equals VALUE (repeatable)");
    app.add_option("--streamlines", r->streamlines,
                   "Streamlines (.vtp, e.g. from granary streamlines) drawn as tubes");
    app.add_option("--streamlines-color-by", r->streamlines_color_by,
                   "Point array colouring the streamlines (default: speed, else the first)");
    app.add_option("--width", r->width, "Image width in pixels")->check(CLI::Range(1, 16384));
    app.add_option("--height", r->height, "Image height in pixels")->check(CLI::Range(1, 16384));
    app.add_flag("--colorbar", r->colorbar, "Draw a colour bar into the image");
    app.add_option("-o,--output", r->output, "frame.exr (colour, depth, IDs) or frame.png")
        ->required();
    app.add_flag("--json", r->json, "Print the summary as JSON");
    app.add_flag("--quiet", r->quiet, "No progress bar and no summary");
    return [r]() { return run_render(*r); };
}

}  // namespace granary::cli
