#include "scene/framebuffer_compare.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "scene/colormap.h"

namespace granary::render {
namespace {

void check_consistent(const Framebuffer& fb, const char* which) {
    const auto n = fb.pixel_count();
    if (fb.width < 0 || fb.height < 0 || fb.rgba.size() != 4 * n || fb.depth.size() != n ||
        fb.object.size() != n || fb.id.size() != n) {
        throw ValueError(fmt::format(
            "framebuffer {} is inconsistent: {} x {} pixels but rgba {}, depth {}, object {}, "
            "id {} values",
            which, fb.width, fb.height, fb.rgba.size(), fb.depth.size(), fb.object.size(),
            fb.id.size()));
    }
}

void check_pair(const Framebuffer& a, const Framebuffer& b) {
    check_consistent(a, "a");
    check_consistent(b, "b");
    if (a.width != b.width || a.height != b.height) {
        throw ValueError(fmt::format("cannot compare a {} x {} framebuffer with a {} x {} one",
                                     a.width, a.height, b.width, b.height));
    }
}

bool same_hit(const Framebuffer& a, const Framebuffer& b, std::size_t i) {
    return a.object[i] == b.object[i] && (a.object[i] == kNoObject || a.id[i] == b.id[i]);
}

int srgb_code(float linear) {
    // The code write_png gives the same value.
    return static_cast<int>(std::lround(255.0 * static_cast<double>(linear_to_srgb(linear))));
}

// Largest 8-bit code difference over the three colour channels of pixel i.
int code_difference(const Framebuffer& a, const Framebuffer& b, std::size_t i) {
    int d = 0;
    for (std::size_t c = 0; c < 3; ++c) {
        d = std::max(d, std::abs(srgb_code(a.rgba[4 * i + c]) - srgb_code(b.rgba[4 * i + c])));
    }
    return d;
}

double resolve_scene_size(const Framebuffer& a, const Framebuffer& b, double given) {
    if (!(given >= 0.0) || !std::isfinite(given)) {
        throw ValueError(fmt::format("scene size must be a positive length, not {}", given));
    }
    if (given > 0.0) {
        return given;
    }
    if (a.scene_diagonal > 0.0f && std::isfinite(a.scene_diagonal)) {
        return a.scene_diagonal;
    }
    if (b.scene_diagonal > 0.0f && std::isfinite(b.scene_diagonal)) {
        return b.scene_diagonal;
    }
    throw ValueError(
        "no scene size to relate depth errors to: neither framebuffer records its scene's "
        "diagonal; give one");
}

}  // namespace

CompareResult compare_framebuffers(const Framebuffer& a, const Framebuffer& b,
                                   const CompareThresholds& thresholds, double scene_size) {
    check_pair(a, b);
    CompareResult r;
    r.width = a.width;
    r.height = a.height;
    r.scene_size = resolve_scene_size(a, b, scene_size);

    const auto n = a.pixel_count();
    std::vector<double> depth_errors;
    double squared_error = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        if (a.covered(i) || b.covered(i)) {
            ++r.covered_pixels;
            if (!same_hit(a, b, i)) {
                ++r.id_mismatch_pixels;
            } else {
                double e = std::abs(static_cast<double>(a.depth[i]) - b.depth[i]) / r.scene_size;
                // Equal infinities (or NaN) must not pass as a small error.
                if (std::isnan(e)) {
                    e = a.depth[i] == b.depth[i] ? 0.0 : std::numeric_limits<double>::infinity();
                }
                depth_errors.push_back(e);
            }
        }
        for (std::size_t c = 0; c < 3; ++c) {
            const double d = static_cast<double>(linear_to_srgb(a.rgba[4 * i + c])) -
                             linear_to_srgb(b.rgba[4 * i + c]);
            squared_error += d * d;
        }
        if (code_difference(a, b, i) > 5) {
            ++r.off_5_pixels;
        }
    }

    r.id_mismatch_share = r.covered_pixels == 0 ? 0.0
                                                : static_cast<double>(r.id_mismatch_pixels) /
                                                      static_cast<double>(r.covered_pixels);
    r.depth_pixels = depth_errors.size();
    if (!depth_errors.empty()) {
        r.depth_error_max = *std::max_element(depth_errors.begin(), depth_errors.end());
        const auto rank =
            static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(depth_errors.size())));
        const auto k = std::max<std::size_t>(rank, 1) - 1;
        std::nth_element(depth_errors.begin(), depth_errors.begin() + static_cast<long>(k),
                         depth_errors.end());
        r.depth_error_p99 = depth_errors[k];
    }
    const double mse = n == 0 ? 0.0 : squared_error / (3.0 * static_cast<double>(n));
    r.psnr_db = mse == 0.0 ? std::numeric_limits<double>::infinity() : -10.0 * std::log10(mse);
    r.off_5_share = n == 0 ? 0.0 : static_cast<double>(r.off_5_pixels) / static_cast<double>(n);

    if (r.id_mismatch_share > thresholds.max_id_mismatch) {
        r.failures.push_back(fmt::format("id mismatch {:.4g}% of covered pixels > {:.4g}%",
                                         100.0 * r.id_mismatch_share,
                                         100.0 * thresholds.max_id_mismatch));
    }
    if (r.depth_error_p99 > thresholds.max_depth_p99) {
        r.failures.push_back(fmt::format("depth error p99 {:.4g} of the scene size > {:.4g}",
                                         r.depth_error_p99, thresholds.max_depth_p99));
    }
    if (r.psnr_db < thresholds.min_psnr_db) {
        r.failures.push_back(
            fmt::format("PSNR {:.4g} dB < {:.4g} dB", r.psnr_db, thresholds.min_psnr_db));
    }
    if (r.off_5_share > thresholds.max_off_5_share) {
        r.failures.push_back(fmt::format("colour off by > 5 codes in {:.4g}% of pixels > {:.4g}%",
                                         100.0 * r.off_5_share,
                                         100.0 * thresholds.max_off_5_share));
    }
    r.passed = r.failures.empty();
    return r;
}

std::vector<std::uint8_t> diff_image_rgb8(const Framebuffer& a, const Framebuffer& b) {
    check_pair(a, b);
    const auto n = a.pixel_count();
    std::vector<std::uint8_t> out(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
        std::uint8_t* p = &out[3 * i];
        if ((a.covered(i) || b.covered(i)) && !same_hit(a, b, i)) {
            p[0] = 255;
            p[1] = 0;
            p[2] = 0;
            continue;
        }
        const int d = code_difference(a, b, i);
        if (d > 5) {
            // 128 just past the limit, full yellow from 60 codes off.
            const int v = 128 + std::min(127, (d - 5) * 127 / 55);
            p[0] = static_cast<std::uint8_t>(v);
            p[1] = static_cast<std::uint8_t>(v);
            p[2] = 0;
            continue;
        }
        const float luminance =
            0.2126f * a.rgba[4 * i] + 0.7152f * a.rgba[4 * i + 1] + 0.0722f * a.rgba[4 * i + 2];
        // Dimmed so that the marks stand out against any reference.
        const auto grey = static_cast<std::uint8_t>(32 + srgb_code(luminance) * 96 / 255);
        p[0] = grey;
        p[1] = grey;
        p[2] = grey;
    }
    return out;
}

}  // namespace granary::render
