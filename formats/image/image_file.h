#pragma once
// Whole-file input and atomic output shared by the image writers and readers.

#include <string>
#include <string_view>

#include "scene/framebuffer.h"

namespace granary::image {

/// The bytes of `path`; throws IoError naming the file and the OS error.
std::string read_whole_file(const std::string& path);
/// Writes `bytes` under a temporary name beside `path`, then commits it in place, so a
/// failed write never leaves a partial file under `path`; throws IoError.
void write_file_atomically(const std::string& path, std::string_view bytes);
/// Throws ValueError (naming `path`, the file it was for) unless `fb` has a size and arrays
/// of that size.
void check_framebuffer(const render::Framebuffer& fb, const std::string& path);

}  // namespace granary::image
