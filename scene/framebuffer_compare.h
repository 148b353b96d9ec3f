#pragma once
// How close two renderings of one scene are: the same thing hit in each pixel (object and id),
// the same depth there, and the same picture. Used to hold two backends to each other and a
// backend to its reference images.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "scene/framebuffer.h"

namespace granary::render {

struct CompareThresholds {
    /// Most id_mismatch_share allowed.
    double max_id_mismatch = 0.005;
    /// Most depth_error_p99 allowed (relative to the scene size).
    double max_depth_p99 = 1e-4;
    /// Least psnr_db allowed.
    double min_psnr_db = 35.0;
    /// Most off_5_share allowed.
    double max_off_5_share = 0.01;
};

struct CompareResult {
    int width = 0;
    int height = 0;
    /// Pixels covered (object != kNoObject) in either framebuffer.
    std::size_t covered_pixels = 0;
    /// Covered pixels whose (object, id) differ, including those covered in one only.
    std::size_t id_mismatch_pixels = 0;
    /// id_mismatch_pixels / covered_pixels (0 when nothing is covered).
    double id_mismatch_share = 0.0;
    /// Pixels covered in both by the same object and id: where depth is compared.
    std::size_t depth_pixels = 0;
    /// |depth a - depth b| / scene_size over depth_pixels: the largest, and the 99th
    /// percentile (nearest rank: the ceil(0.99 n)-th smallest). 0 when depth_pixels is 0.
    double depth_error_max = 0.0;
    double depth_error_p99 = 0.0;
    /// Peak signal-to-noise ratio of RGB encoded with the sRGB function (peak 1), over every
    /// pixel; +infinity when the encoded colours are identical. Alpha is not compared.
    double psnr_db = 0.0;
    /// Pixels where some channel's 8-bit sRGB code (round(255 encoded)) differs by more than 5,
    /// and their share of all pixels.
    std::size_t off_5_pixels = 0;
    double off_5_share = 0.0;
    /// The length depth errors are divided by.
    double scene_size = 0.0;
    bool passed = false;
    /// One line per threshold not met, with the value and the threshold.
    std::vector<std::string> failures;
};

/// Compares `a` (the reference) with `b`. `scene_size` 0 takes a.scene_diagonal, else
/// b.scene_diagonal; throws ValueError if neither is set, if the sizes differ, or if a
/// framebuffer's arrays do not match its size.
CompareResult compare_framebuffers(const Framebuffer& a, const Framebuffer& b,
                                   const CompareThresholds& thresholds, double scene_size = 0.0);

/// A picture of where `b` differs from `a`: 8-bit RGB, row 0 at the top. Pixels whose
/// (object, id) differ are red; colour off by more than 5 codes is yellow, brighter the larger
/// the error; everything else is the reference's grey level, dimmed. Throws ValueError as
/// compare_framebuffers does for sizes.
std::vector<std::uint8_t> diff_image_rgb8(const Framebuffer& a, const Framebuffer& b);

}  // namespace granary::render
