#pragma once
// Framebuffers as OpenEXR files: every channel kept losslessly, so a file read back is the
// framebuffer that was written, bit for bit.
//
// Channels: R, G, B, A (FLOAT, linear, not premultiplied), Z (FLOAT eye depth, +inf where
// nothing was hit), object (UINT), id.lo and id.hi (UINT: the low and high 32 bits of the
// 64-bit id). Attribute granary:sceneDiagonal (float) holds Framebuffer::scene_diagonal.
// ZIP compression.

#include <string>

#include "scene/framebuffer.h"

namespace granary::image {

/// Writes `fb` to `path` atomically (temporary beside it, then committed); throws ValueError
/// for an empty or inconsistent framebuffer, IoError if the file cannot be written.
void write_exr(const std::string& path, const render::Framebuffer& fb);

/// Reads a file written by write_exr. Throws IoError if it cannot be read, FormatError naming
/// the file if it is not OpenEXR, lacks a channel (named) or is damaged. R, G, B, A and Z may
/// be HALF (widened to float); object, id.lo and id.hi must be UINT. A missing
/// granary:sceneDiagonal reads as 0.
render::Framebuffer read_exr(const std::string& path);

}  // namespace granary::image
