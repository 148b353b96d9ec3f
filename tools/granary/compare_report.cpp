// The table `granary compare` prints, shared with `granary demo`.
#include "tools/granary/compare_report.h"

#include <fmt/format.h>

#include <cmath>

namespace granary::cli {

namespace {

const char* verdict(bool ok) {
    return ok ? "ok" : "FAIL";
}

}  // namespace

void print_compare_table(const std::string& reference, const std::string& candidate,
                         const std::string& diff, const render::CompareThresholds& t,
                         const render::CompareResult& r) {
    fmt::print("{} against {} (reference): {} x {} pixels, {} covered, scene size {:.4g}\n",
               candidate, reference, r.width, r.height, r.covered_pixels, r.scene_size);
    fmt::print("  {:<20} {:>12}   {:<14} {}\n", "id mismatch",
               fmt::format("{:.3f} %", 100.0 * r.id_mismatch_share),
               fmt::format("max {:.3g} %", 100.0 * t.max_id_mismatch),
               verdict(r.id_mismatch_share <= t.max_id_mismatch));
    fmt::print("  {:<20} {:>12.3e}   {:<14} {}\n", "depth error p99", r.depth_error_p99,
               fmt::format("max {:.3g}", t.max_depth_p99),
               verdict(r.depth_error_p99 <= t.max_depth_p99));
    fmt::print("  {:<20} {:>12.3e}\n", "depth error max", r.depth_error_max);
    fmt::print(
        "  {:<20} {:>12}   {:<14} {}\n", "PSNR (sRGB)",
        std::isfinite(r.psnr_db) ? fmt::format("{:.2f} dB", r.psnr_db) : std::string("identical"),
        fmt::format("min {:.3g} dB", t.min_psnr_db), verdict(r.psnr_db >= t.min_psnr_db));
    fmt::print("  {:<20} {:>12}   {:<14} {}\n", "off by > 5 codes",
               fmt::format("{:.3f} %", 100.0 * r.off_5_share),
               fmt::format("max {:.3g} %", 100.0 * t.max_off_5_share),
               verdict(r.off_5_share <= t.max_off_5_share));
    if (!diff.empty()) {
        fmt::print("  diff picture         {}\n", diff);
    }
    fmt::print("{}\n", r.passed ? "passed" : "FAILED");
}

}  // namespace granary::cli
