// `granary render`: pictures of a store's steps through any backend of the registry, as EXR
// (colour, depth and particle IDs, for `granary compare`) or PNG (for people).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "backends/colorbar.h"
#include "backends/colormap.h"
#include "backends/registry.h"
#include "core/error.h"
#include "core/progress.h"
#include "filters/render/store_scene.h"
#include "formats/image/exr_image.h"
#include "formats/image/png_image.h"
#include "formats/vtk_xml/vtp_polyline_reader.h"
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

// The default view: from the front, to the left and above, z up; fitted to the bounds.
render::Camera default_camera(const render::Bounds& bounds, int width, int height) {
    render::Camera c;
    c.look_at = bounds.empty() ? glm::vec3(0.0f) : bounds.center();
    c.eye = c.look_at + glm::vec3(-0.55f, -1.0f, 0.6f);
    c.up = {0.0f, 0.0f, 1.0f};
    return render::fit_camera(c, bounds, width, height);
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
    (void)render::ColorMap::named(r.colormap);  // a bad name fails before any work
    auto renderer = render::create_renderer(r.backend);

    filters::StoreSceneRequest q;
    q.color_by = r.color_by;
    if (q.color_by.empty()) {
        const auto names = store.attribute_names({});
        if (std::find(names.begin(), names.end(), "velocity") != names.end()) {
            q.color_by = "velocity";
        }
    }
    // "type" names the particle type whatever the exporter called it.
    if (q.color_by == "type") {
        const auto names = store.attribute_names({});
        for (const char* alias : {"type", "material", "particle_type", "species"}) {
            if (std::find(names.begin(), names.end(), alias) != names.end()) {
                q.color_by = alias;
                break;
            }
        }
    }
    q.colormap = r.colormap;
    q.opacity_by = r.opacity_by;
    std::tie(q.opacity_lo, q.opacity_hi) = parse_float_pair(r.opacity, "--opacity");
    if (!r.opacity_range.empty()) {
        q.opacity_range = parse_float_pair(r.opacity_range, "--opacity-range");
    }
    q.surfaces = r.surfaces == "on";
    q.surface_opacity = r.surface_opacity;
    q.radius = r.radius;
    // One colour range for every frame, so that a sequence can be compared frame to frame.
    if (!r.range.empty()) {
        q.color_range = parse_float_pair(r.range, "--range");
    } else if (!q.color_by.empty()) {
        float lo = std::numeric_limits<float>::infinity();
        float hi = -lo;
        for (std::size_t s = first; s <= last; ++s) {
            const auto p = store.read_step(s, {q.color_by});
            const auto rs =
                filters::finite_range(filters::particle_scalar(store, p, {q.color_by}, q.color_by));
            lo = std::min(lo, rs.first);
            hi = std::max(hi, rs.second);
        }
        q.color_range = std::pair{lo, hi};
    }
    std::optional<vtk_xml::Polylines> lines;
    if (!r.pathlines.empty()) {
        lines = vtk_xml::read_vtp_polylines(r.pathlines, r.pathlines_color_by);
    }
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
        q.step = s;
        auto scene = filters::scene_from_store(store, q);
        if (lines) {
            render::TubeSet tubes;
            tubes.name = "pathlines";
            tubes.points.resize(lines->xyz.size() / 3);
            for (std::size_t i = 0; i < tubes.points.size(); ++i) {
                tubes.points[i] = {lines->xyz[3 * i], lines->xyz[3 * i + 1], lines->xyz[3 * i + 2]};
            }
            tubes.line_starts = lines->line_starts;
            float radius = r.tube_radius;
            if (radius <= 0.0f && !scene.particles.empty()) {
                std::vector<float> radii;
                for (const auto& sp : scene.particles[0].spheres) {
                    radii.push_back(sp.w);
                }
                std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
                radius = 0.5f * radii[radii.size() / 2];
            }
            tubes.radius = radius > 0.0f ? radius : 0.002f * scene.bounds().diagonal();
            if (!lines->values.empty()) {
                tubes.coloring.scalar = lines->values;
                const auto range = filters::finite_range(lines->values);
                tubes.coloring.mapping = {"plasma", range.first, range.second};
            } else {
                tubes.coloring.color = {0.9f, 0.25f, 0.1f};
            }
            scene.tubes.push_back(std::move(tubes));
        }
        if (!camera) {  // fixed for the whole sequence: chosen on its first frame
            if (!r.camera.empty()) {
                camera = render::read_camera_file(r.camera);
                if (camera->auto_fit) {
                    camera = render::fit_camera(*camera, scene.bounds(), r.width, r.height);
                }
            } else {
                camera = default_camera(scene.bounds(), r.width, r.height);
            }
            camera->auto_fit = false;  // as used: a saved camera reproduces this view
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
            meshes, lines ? fmt::format(", {} pathlines", lines->line_count()) : "",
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
