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
#include "filters/render/store_view.h"
#include "formats/image/exr_image.h"
#include "formats/image/png_image.h"
#include "scene/colorbar.h"
#include "tools/granary/cli_values.h"
#include "tools/granary/command_table.h"
#include "tools/granary/render_command.h"

namespace granary::cli {
namespace {

// frame.png → frame_0012.png for step 12 of a sequence.
std::string frame_path(const std::filesystem::path& out, std::size_t step) {
    auto name = out.stem().string() + fmt::format("_{:04d}", step) + out.extension().string();
    return (out.parent_path() / name).string();
}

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
    const auto& q = view.request();
    render::RenderSettings settings;
    settings.width = r.width;
    settings.height = r.height;
    settings.mode = r.mode;
    settings.quality =
        r.quality == "reference" ? render::Quality::reference : render::Quality::interactive;
    settings.samples_per_pixel = r.samples;

    std::optional<render::Camera> camera;
    ProgressBar bar("render", last - first + 1, sequence && !r.quiet && !r.json);
    nlohmann::json frames = nlohmann::json::array();
    double render_seconds = 0.0;
    render::Framebuffer fb;
    std::size_t particles = 0;
    std::size_t meshes = 0;
    for (std::size_t s = first; s <= last; ++s) {
        auto scene = view.scene(s);
        if (!camera) {  // fixed for the whole sequence: chosen on its first frame
            camera = filters::choose_camera(r.camera, scene.bounds(), r.width, r.height);
            if (!r.save_camera.empty()) {
                render::write_camera_file(r.save_camera, *camera);
            }
        }
        const auto start = std::chrono::steady_clock::now();
        renderer->set_scene(scene);
        renderer->render(*camera, settings, fb);
        render_seconds +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (r.colorbar && q.color_range && !q.color_by.empty()) {
            render::draw_colorbar(fb, render::ColorMap::named(q.colormap), q.color_range->first,
                                  q.color_range->second, q.color_by);
        }
        const auto path = sequence ? frame_path(out, s) : r.output;
        write_image(path, fb);
        particles = scene.particles.empty() ? 0 : scene.particles[0].size();
        meshes = scene.meshes.size();
        frames.push_back({{"step", s}, {"file", path}, {"particles", particles}});
        bar.advance();
    }
    bar.finish();
    if (r.json) {
        fmt::print("{}\n", nlohmann::json{{"backend", r.backend},
                                          {"width", r.width},
                                          {"height", r.height},
                                          {"quality", r.quality},
                                          {"color_by", q.color_by},
                                          {"frames", frames},
                                          {"render_seconds", render_seconds}}
                               .dump(2));
    } else if (!r.quiet) {
        fmt::print(
            "{}: {} frame{} of {}×{} ({}, {}), {} particles, {} surfaces{}, {:.2f} s "
            "rendering\n",
            sequence ? frame_path(out, first) + " …" : r.output, frames.size(),
            frames.size() == 1 ? "" : "s", r.width, r.height, r.backend, r.quality, particles,
            meshes,
            view.pathline_count() > 0 ? fmt::format(", {} pathlines", view.pathline_count()) : "",
            render_seconds);
    }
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
                   "Tube radius (default: half the median particle radius)")
        ->check(CLI::PositiveNumber);
    app.add_option("--radius", r->radius,
                   "Particle radius when the store has no radius or diameter attribute")
        ->check(CLI::PositiveNumber);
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
