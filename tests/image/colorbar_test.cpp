// The colour bar: the ramp is the colour map row by row, and nothing outside its box changes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>

#include "core/error.h"
#include "scene/colorbar.h"
#include "scene/colormap.h"

namespace granary::render {
namespace {

Framebuffer noise(int w, int h) {
    Framebuffer fb(w, h);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (auto& v : fb.rgba) {
        v = unit(rng);
    }
    for (std::size_t i = 0; i < fb.pixel_count(); ++i) {
        fb.depth[i] = unit(rng);
        fb.object[i] = static_cast<std::uint32_t>(rng() % 3);
        fb.id[i] = rng();
    }
    return fb;
}

bool inside_box(const ColorbarLayout& l, int x, int y) {
    return x >= l.box_x && x < l.box_x + l.box_width && y >= l.box_y && y < l.box_y + l.box_height;
}

class Colorbar : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(Colorbar, RampIsTheMapAndOnlyTheBoxChanges) {
    const auto [w, h] = GetParam();
    const auto& map = ColorMap::named("viridis");
    const auto before = noise(w, h);
    auto fb = before;
    draw_colorbar(fb, map, -2.5f, 1250.0f, "speed_m/s");
    const auto l = colorbar_layout(w, h, -2.5f, 1250.0f, "speed_m/s");

    // Sized relative to the image, at its right edge.
    EXPECT_EQ(l.bar_height, static_cast<int>(std::lround(0.6 * h)));
    EXPECT_GE(l.bar_width, static_cast<int>(std::lround(0.03 * w)));
    EXPECT_GT(l.bar_x, w / 2);
    EXPECT_GE(l.box_x, 0);
    EXPECT_LE(l.box_x + l.box_width, w);
    EXPECT_LE(l.box_y + l.box_height, h);

    const int centre = l.bar_x + l.bar_width / 2;
    const int bottom = l.bar_y + l.bar_height - 1;
    for (int y = l.bar_y; y <= bottom; ++y) {
        const float t = static_cast<float>(bottom - y) / static_cast<float>(l.bar_height - 1);
        const auto want = map.sample_linear(t);
        const float* p = &fb.rgba[4 * fb.index(centre, y)];
        ASSERT_NEAR(p[0], want.x, 1e-6f) << "row " << y;
        ASSERT_NEAR(p[1], want.y, 1e-6f) << "row " << y;
        ASSERT_NEAR(p[2], want.z, 1e-6f) << "row " << y;
        ASSERT_EQ(p[3], 1.0f);
    }
    // Top is hi, bottom is lo.
    const auto top = map.sample_linear(1.0f);
    const auto low = map.sample_linear(0.0f);
    EXPECT_EQ(fb.rgba[4 * fb.index(centre, l.bar_y)], top.x);
    EXPECT_EQ(fb.rgba[4 * fb.index(centre, bottom)], low.x);
    // The frame around the ramp is black.
    EXPECT_EQ(fb.rgba[4 * fb.index(centre, l.bar_y - 1)], 0.0f);
    EXPECT_EQ(fb.rgba[4 * fb.index(centre, bottom + 1)], 0.0f);
    EXPECT_EQ(fb.rgba[4 * fb.index(l.bar_x - 1, (l.bar_y + bottom) / 2)], 0.0f);

    // Text was drawn: black pixels right of the ramp (values) and above it (label).
    int value_ink = 0;
    int label_ink = 0;
    for (int y = l.box_y; y < l.box_y + l.box_height; ++y) {
        for (int x = l.box_x; x < l.box_x + l.box_width; ++x) {
            if (fb.rgba[4 * fb.index(x, y)] == 0.0f && fb.rgba[4 * fb.index(x, y) + 1] == 0.0f) {
                value_ink += x > l.bar_x + l.bar_width + 3 * l.scale ? 1 : 0;
                label_ink += y < l.bar_y - 2 * l.scale ? 1 : 0;
            }
        }
    }
    EXPECT_GT(value_ink, 5 * 10 * l.scale * l.scale);
    EXPECT_GT(label_ink, 9 * 8 * l.scale * l.scale);

    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            if (inside_box(l, x, y)) {
                continue;
            }
            const auto i = fb.index(x, y);
            for (std::size_t c = 0; c < 4; ++c) {
                ASSERT_EQ(fb.rgba[4 * i + c], before.rgba[4 * i + c]) << x << "," << y;
            }
        }
    }
    EXPECT_EQ(fb.depth, before.depth);
    EXPECT_EQ(fb.object, before.object);
    EXPECT_EQ(fb.id, before.id);
}

INSTANTIATE_TEST_SUITE_P(Sizes, Colorbar,
                         ::testing::Values(std::pair{320, 240}, std::pair{1280, 720},
                                           std::pair{1920, 1080}, std::pair{400, 900}));

TEST(ColorbarScale, FontGrowsWithTheImage) {
    EXPECT_EQ(colorbar_layout(320, 240, 0, 1, "x").scale, 1);
    EXPECT_EQ(colorbar_layout(1280, 720, 0, 1, "x").scale, 2);
    EXPECT_EQ(colorbar_layout(3840, 2160, 0, 1, "x").scale, 7);
}

TEST(ColorbarScale, TinyImagesAreLeftAlone) {
    const auto before = noise(12, 3);
    auto fb = before;
    draw_colorbar(fb, ColorMap::named("turbo"), 0.0f, 1.0f, "label");
    EXPECT_EQ(fb.rgba, before.rgba);
}

TEST(ColorbarScale, NonFiniteRangeIsAValueError) {
    Framebuffer fb(100, 100);
    EXPECT_THROW(draw_colorbar(fb, ColorMap::named("viridis"), 0.0f,
                               std::numeric_limits<float>::infinity(), "x"),
                 ValueError);
}

}  // namespace
}  // namespace granary::render
