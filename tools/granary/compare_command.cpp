// `granary compare`: holds one rendering (B) to another (A, the reference): same object and id
// per pixel, same depth there, same picture. Exit 0 when every threshold is met, 1 when one is
// not (or a file cannot be read), 2 for bad arguments or framebuffers of different sizes.
#include <fmt/format.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/error.h"
#include "core/log.h"
#include "formats/image/exr_image.h"
#include "formats/image/png_image.h"
#include "scene/framebuffer_compare.h"
#include "tools/granary/command_table.h"
#include "tools/granary/compare_report.h"

namespace granary::cli {
namespace {

struct CompareRequest {
    std::string reference;
    std::string candidate;
    std::string diff;
    bool json = false;
    render::CompareThresholds thresholds;
    double scene_size = 0.0;
};

// JSON has no infinity: an infinite value (identical pictures' PSNR) is written as null.
nlohmann::json number(double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json result_json(const CompareRequest& q, const render::CompareResult& r) {
    const auto& t = q.thresholds;
    nlohmann::json j = {
        {"reference", q.reference},
        {"candidate", q.candidate},
        {"width", r.width},
        {"height", r.height},
        {"passed", r.passed},
        {"covered_pixels", r.covered_pixels},
        {"id_mismatch_pixels", r.id_mismatch_pixels},
        {"id_mismatch_share", r.id_mismatch_share},
        {"depth_pixels", r.depth_pixels},
        {"depth_error_max", number(r.depth_error_max)},
        {"depth_error_p99", number(r.depth_error_p99)},
        {"psnr_db", number(r.psnr_db)},
        {"off_5_pixels", r.off_5_pixels},
        {"off_5_share", r.off_5_share},
        {"scene_size", r.scene_size},
        {"thresholds",
         {{"max_id_mismatch", t.max_id_mismatch},
          {"max_depth_p99", t.max_depth_p99},
          {"min_psnr_db", t.min_psnr_db},
          {"max_off_5_share", t.max_off_5_share}}},
        {"failures", r.failures},
    };
    j["diff"] = q.diff.empty() ? nlohmann::json(nullptr) : nlohmann::json(q.diff);
    return j;
}

}  // namespace

Action setup_compare(CLI::App& app) {
    auto q = std::make_shared<CompareRequest>();
    app.add_option("reference", q->reference, "The reference framebuffer (.exr), A")->required();
    app.add_option("candidate", q->candidate, "The framebuffer held to it (.exr), B")->required();
    app.add_option("--diff", q->diff,
                   "Write a PNG of the differences: ids that differ red, colour off by more "
                   "than 5 codes yellow, the rest the reference in dim grey");
    app.add_flag("--json", q->json,
                 "Print the result as JSON (an infinite PSNR, identical pictures, is null)");
    app.add_option("--max-id-mismatch", q->thresholds.max_id_mismatch,
                   "Most share of covered pixels whose object or id differ")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    app.add_option("--max-depth-error", q->thresholds.max_depth_p99,
                   "Most 99th-percentile depth error, relative to the scene size, where both "
                   "hit the same thing")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    app.add_option("--min-psnr", q->thresholds.min_psnr_db,
                   "Least PSNR in dB of the sRGB-encoded colour")
        ->capture_default_str();
    app.add_option("--max-off-share", q->thresholds.max_off_5_share,
                   "Most share of pixels with a colour channel more than 5 of 255 codes off")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    app.add_option("--scene-size", q->scene_size,
                   "Length depth errors are relative to (default: the scene diagonal the "
                   "reference, else the candidate, records)")
        ->check(CLI::PositiveNumber);
    app.footer(
        "Exit status: 0 when every threshold is met, 1 when one is not or a file cannot be "
        "read, 2 for bad arguments or framebuffers of different sizes.");
    return [q]() -> int {
        const auto a = image::read_exr(q->reference);
        const auto b = image::read_exr(q->candidate);
        const auto r = render::compare_framebuffers(a, b, q->thresholds, q->scene_size);
        if (!q->diff.empty()) {
            image::write_png_rgb8(q->diff, a.width, a.height, render::diff_image_rgb8(a, b));
        }
        if (q->json) {
            fmt::print("{}\n", result_json(*q, r).dump(2));
        } else {
            print_compare_table(q->reference, q->candidate, q->diff, q->thresholds, r);
        }
        if (!r.passed) {
            for (const auto& f : r.failures) {
                log::error("{}: {}", q->candidate, f);
            }
            return kFailure;
        }
        return kOk;
    };
}

}  // namespace granary::cli
