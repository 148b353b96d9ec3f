// `granary demo`: the data set and summary that README's first command shows: the ribbon
// blender generated as EnSight, converted into a store, and the pathlines of a few particles
// written for ParaView and as CSV, and one step rendered with the Embree backend and again with
// the OpenGL backend's exact impostors, with the comparison of the two.
#include <fmt/format.h>

#include <memory>

#include "converters/ensight_to_store.h"
#include "core/error.h"
#include "core/log.h"
#include "filters/pathlines/csv_sink.h"
#include "filters/pathlines/vtp_sink.h"
#include "formats/image/exr_image.h"
#include "formats/image/png_image.h"
#include "scene/framebuffer_compare.h"
#include "tools/granary/command_table.h"
#include "tools/granary/compare_report.h"
#include "tools/granary/generate_command.h"
#include "tools/granary/render_command.h"
#include "tools/granary/store_info.h"

namespace granary::cli {

Action setup_demo(CLI::App& app) {
    auto out = std::make_shared<std::filesystem::path>("build/demo");
    app.add_option("out-dir", *out, "Folder for the demo data sets")->default_str("build/demo");
    return [out]() -> int {
        GenerateRequest request;
        request.case_name = "ribbon-blender";
        request.out_dir = *out / "ribbon-blender";
        request.force = true;
        const auto summary = run_generate(request);
        print_summary(summary, request);

        const auto store = *out / "ribbon-blender.granary";
        convert::ConvertOptions options;
        options.replace = true;
        const auto c =
            convert::convert_ensight(request.out_dir / summary.case_file, store, options);
        fmt::print("\nconverted in {:.1f} s:\n", c.seconds);
        print_store_info(store.string(), false);

        // A few particles from the core and from the shell of the bed.
        filters::PathlineRequest paths;
        paths.ids = {1, 2500, 25000, 50000, 75000, 99999};
        const auto s = store::Store::open(store);
        filters::VtpPathlineSink vtp(*out / "pathlines.vtp");
        const auto p = filters::extract_pathlines(s, paths, vtp);
        filters::CsvPathlineSink csv(*out / "pathlines.csv");
        (void)filters::extract_pathlines(s, paths, csv);
        fmt::print("\npathlines of {} particles ({} points): {} and {}\n", p.particles, p.samples,
                   (*out / "pathlines.vtp").string(), (*out / "pathlines.csv").string());
        // One step with the turning ribbons, the pathlines as tubes and a see-through trough,
        // ray traced: a picture (PNG) and the framebuffer with depth and IDs (EXR).
        RenderRequest frame;
        frame.store = store.string();
        frame.step = 25;
        frame.pathlines = (*out / "pathlines.vtp").string();
        frame.surface_opacity = 0.35f;
        frame.colorbar = true;
        frame.width = 1280;
        frame.height = 720;
        frame.save_camera = (*out / "camera.json").string();
        frame.output = (*out / "frame.png").string();
        fmt::print("\n");
        if (const int rc = run_render(frame); rc != kOk) {
            return rc;
        }
        frame.camera = frame.save_camera;
        frame.save_camera.clear();
        frame.colorbar = false;
        frame.output = (*out / "frame.exr").string();
        if (const int rc = run_render(frame); rc != kOk) {
            return rc;
        }
        // The same frame through the GPU backend's exact impostors, held to the ray tracer's.
        frame.backend = "opengl";
        frame.mode = "exact";
        frame.output = (*out / "frame-opengl.exr").string();
        try {
            if (const int rc = run_render(frame); rc != kOk) {
                return rc;
            }
        } catch (const Error& e) {
            log::warn("the opengl backend could not render here: {}", e.what());
            return kOk;
        }
        const auto reference = (*out / "frame.exr").string();
        const auto diff = (*out / "frame-opengl-diff.png").string();
        const auto a = image::read_exr(reference);
        const auto b = image::read_exr(frame.output);
        const render::CompareThresholds thresholds;
        const auto r = render::compare_framebuffers(a, b, thresholds);
        image::write_png_rgb8(diff, a.width, a.height, render::diff_image_rgb8(a, b));
        fmt::print("\nopengl (exact) against embree:\n");
        print_compare_table(reference, frame.output, diff, thresholds, r);
        return kOk;
    };
}

}  // namespace granary::cli
