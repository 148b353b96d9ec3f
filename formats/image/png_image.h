#pragma once
// Framebuffers as 8-bit sRGB PNG pictures (for people; EXR keeps the data).

#include <cstdint>
#include <string>
#include <vector>

#include "scene/framebuffer.h"

namespace granary::image {

/// Writes the colour of `fb` encoded with the sRGB transfer function, rounded to the nearest
/// 8-bit code; with `with_alpha`, an alpha channel (linear, round(255 a)) too. Atomic (temporary
/// beside `path`, then committed). Throws ValueError for an empty or inconsistent framebuffer,
/// IoError if the file cannot be written.
void write_png(const std::string& path, const render::Framebuffer& fb, bool with_alpha = false);

/// Writes already-encoded 8-bit RGB pixels, row 0 at the top (e.g. a difference picture).
void write_png_rgb8(const std::string& path, int width, int height,
                    const std::vector<std::uint8_t>& rgb);

}  // namespace granary::image
