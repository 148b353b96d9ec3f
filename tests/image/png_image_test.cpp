// PNG pictures: 8-bit sRGB codes, checked by reading the file back with libpng itself.
#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "formats/image/png_image.h"
#include "scene/framebuffer.h"
#include "tests/support/scratch.h"

namespace granary::image {
namespace {

using render::Framebuffer;

struct Picture {
    int width = 0;
    int height = 0;
    int channels = 0;
    std::vector<std::uint8_t> pixels;
};

Picture read_png(const std::string& path, bool alpha) {
    png_image image;
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    EXPECT_NE(png_image_begin_read_from_file(&image, path.c_str()), 0) << image.message;
    EXPECT_EQ((image.format & PNG_FORMAT_FLAG_ALPHA) != 0, alpha);
    image.format = alpha ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB;
    Picture p;
    p.width = static_cast<int>(image.width);
    p.height = static_cast<int>(image.height);
    p.channels = alpha ? 4 : 3;
    p.pixels.resize(PNG_IMAGE_SIZE(image));
    EXPECT_NE(png_image_finish_read(&image, nullptr, p.pixels.data(), 0, nullptr), 0)
        << image.message;
    return p;
}

// The sRGB encoding written out independently of the library under test, in double.
int srgb_code(double linear) {
    const double c = std::fmin(std::fmax(linear, 0.0), 1.0);
    const double e = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
    return static_cast<int>(std::lround(255.0 * e));
}

Framebuffer ramp(int w, int h) {
    Framebuffer fb(w, h);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const auto i = fb.index(x, y);
            fb.rgba[4 * i + 0] = static_cast<float>(x) / static_cast<float>(w - 1);
            fb.rgba[4 * i + 1] = static_cast<float>(y) / static_cast<float>(h - 1);
            fb.rgba[4 * i + 2] = 0.0021f * static_cast<float>(x + y);  // crosses 0.0031308
            fb.rgba[4 * i + 3] = static_cast<float>(x + y) / static_cast<float>(w + h - 2);
        }
    }
    fb.rgba[0] = -0.5f;  // clamped to 0
    fb.rgba[4] = 7.0f;   // clamped to 1
    return fb;
}

TEST(Png, ColourIsSrgbEncodedAndRounded) {
    const auto fb = ramp(61, 17);
    const auto path = testing::scratch_path("ramp.png").string();
    write_png(path, fb);
    const auto p = read_png(path, false);
    ASSERT_EQ(p.width, 61);
    ASSERT_EQ(p.height, 17);
    for (std::size_t i = 0; i < fb.pixel_count(); ++i) {
        for (std::size_t c = 0; c < 3; ++c) {
            ASSERT_EQ(p.pixels[3 * i + c], srgb_code(fb.rgba[4 * i + c]))
                << "pixel " << i << " channel " << c;
        }
    }
    EXPECT_EQ(p.pixels[0], 0);
    EXPECT_EQ(p.pixels[3], 255);
}

TEST(Png, KnownCodes) {
    Framebuffer fb(4, 1);
    const float values[] = {0.0f, 1.0f, 0.5f, 0.001f};
    for (int x = 0; x < 4; ++x) {
        for (int c = 0; c < 3; ++c) {
            fb.rgba[4 * static_cast<std::size_t>(x) + static_cast<std::size_t>(c)] = values[x];
        }
    }
    const auto path = testing::scratch_path("codes.png").string();
    write_png(path, fb);
    const auto p = read_png(path, false);
    EXPECT_EQ(p.pixels[0], 0);
    EXPECT_EQ(p.pixels[3], 255);
    EXPECT_EQ(p.pixels[6], 188);  // 255 * 0.735357 = 187.52
    EXPECT_EQ(p.pixels[9], 3);    // 255 * 12.92 * 0.001 = 3.29
}

TEST(Png, AlphaIsLinear) {
    const auto fb = ramp(9, 5);
    const auto path = testing::scratch_path("alpha.png").string();
    write_png(path, fb, true);
    const auto p = read_png(path, true);
    for (std::size_t i = 0; i < fb.pixel_count(); ++i) {
        ASSERT_EQ(p.pixels[4 * i + 3], std::lround(255.0 * fb.rgba[4 * i + 3])) << i;
        ASSERT_EQ(p.pixels[4 * i + 1], srgb_code(fb.rgba[4 * i + 1])) << i;
    }
}

TEST(Png, Rgb8IsWrittenAsGiven) {
    const int w = 5;
    const int h = 3;
    std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w * h * 3));
    for (std::size_t i = 0; i < rgb.size(); ++i) {
        rgb[i] = static_cast<std::uint8_t>(i * 17);
    }
    const auto path = testing::scratch_path("diff.png").string();
    write_png_rgb8(path, w, h, rgb);
    const auto p = read_png(path, false);
    EXPECT_EQ(p.pixels, rgb);
    EXPECT_THROW(write_png_rgb8(path, w, h + 1, rgb), ValueError);
}

TEST(Png, ErrorsNameTheFile) {
    const auto path = testing::scratch_path("no-such-folder/x.png").string();
    try {
        write_png(path, ramp(3, 3));
        FAIL() << "no exception";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
    EXPECT_THROW(write_png(testing::scratch_path("e.png").string(), Framebuffer{}), ValueError);
}

}  // namespace
}  // namespace granary::image
