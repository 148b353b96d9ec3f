#include "formats/image/png_image.h"

#include <fmt/format.h>
#include <png.h>

#include <cmath>
#include <cstring>
#include <string>

#include "core/error.h"
#include "formats/image/image_file.h"
#include "scene/colormap.h"

namespace granary::image {
namespace {

std::uint8_t to_byte(float unit) {
    // Callers pass values already in [0, 1]; in double so that ties round as written.
    return static_cast<std::uint8_t>(std::lround(255.0 * static_cast<double>(unit)));
}

// Encodes with libpng's simplified API, which reports errors instead of longjmp-ing through
// our frames, then writes the bytes atomically.
void write_encoded(const std::string& path, int width, int height, bool alpha,
                   const std::uint8_t* pixels) {
    png_image image;
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    image.width = static_cast<png_uint_32>(width);
    image.height = static_cast<png_uint_32>(height);
    image.format = alpha ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB;
    const auto stride = static_cast<png_int_32>(width * (alpha ? 4 : 3));

    png_alloc_size_t size = 0;
    if (png_image_write_to_memory(&image, nullptr, &size, 0, pixels, stride, nullptr) == 0) {
        const std::string message = image.message;
        png_image_free(&image);
        throw IoError(fmt::format("cannot write '{}' as PNG: {}", path, message));
    }
    std::string bytes(size, '\0');
    if (png_image_write_to_memory(&image, bytes.data(), &size, 0, pixels, stride, nullptr) == 0) {
        const std::string message = image.message;
        png_image_free(&image);
        throw IoError(fmt::format("cannot write '{}' as PNG: {}", path, message));
    }
    bytes.resize(size);
    write_file_atomically(path, bytes);
}

}  // namespace

void write_png(const std::string& path, const render::Framebuffer& fb, bool with_alpha) {
    check_framebuffer(fb, path);
    const std::size_t channels = with_alpha ? 4 : 3;
    const auto n = fb.pixel_count();
    std::vector<std::uint8_t> pixels(n * channels);
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t c = 0; c < 3; ++c) {
            pixels[i * channels + c] = to_byte(render::linear_to_srgb(fb.rgba[4 * i + c]));
        }
        if (with_alpha) {
            const float a = fb.rgba[4 * i + 3];
            pixels[i * channels + 3] = to_byte(a > 0.0f ? (a < 1.0f ? a : 1.0f) : 0.0f);
        }
    }
    write_encoded(path, fb.width, fb.height, with_alpha, pixels.data());
}

void write_png_rgb8(const std::string& path, int width, int height,
                    const std::vector<std::uint8_t>& rgb) {
    if (width <= 0 || height <= 0 ||
        rgb.size() != 3 * static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
        throw ValueError(
            fmt::format("cannot write '{}': {} bytes are not the RGB pixels of a {} x {} picture",
                        path, rgb.size(), width, height));
    }
    write_encoded(path, width, height, false, rgb.data());
}

}  // namespace granary::image
