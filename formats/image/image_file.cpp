#include "formats/image/image_file.h"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>

#include "core/error.h"
#include "core/staged_file.h"

namespace granary::image {

std::string read_whole_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw IoError(fmt::format("cannot open '{}': {}", path, std::strerror(errno)));
    }
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) {
        throw IoError(fmt::format("cannot read '{}': {}", path, std::strerror(errno)));
    }
    return bytes;
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
    StagedFile file(path, "partial", 1 << 20);
    file.write(bytes);
    file.commit();
}

void check_framebuffer(const render::Framebuffer& fb, const std::string& path) {
    if (fb.width <= 0 || fb.height <= 0) {
        throw ValueError(fmt::format("cannot write '{}': the framebuffer is empty ({} x {} pixels)",
                                     path, fb.width, fb.height));
    }
    const auto n = fb.pixel_count();
    if (fb.rgba.size() != 4 * n || fb.depth.size() != n || fb.object.size() != n ||
        fb.id.size() != n) {
        throw ValueError(fmt::format(
            "cannot write '{}': the framebuffer's arrays do not match its {} x {} pixels "
            "(rgba {}, depth {}, object {}, id {})",
            path, fb.width, fb.height, fb.rgba.size(), fb.depth.size(), fb.object.size(),
            fb.id.size()));
    }
}

}  // namespace granary::image
