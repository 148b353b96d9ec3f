// Colour maps: the tables as published, the one sampling rule, and the sRGB functions.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "backends/colormap.h"
#include "core/error.h"

namespace granary::render {
namespace {

void expect_vec_eq(const glm::vec3& a, const glm::vec3& b) {
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.y, b.y);
    EXPECT_EQ(a.z, b.z);
}

TEST(ColorMap, EveryNamedMapExists) {
    const auto names = ColorMap::names();
    ASSERT_EQ(names,
              (std::vector<std::string>{"viridis", "plasma", "coolwarm", "turbo", "greyscale"}));
    for (const auto& n : names) {
        const auto& m = ColorMap::named(n);
        EXPECT_EQ(m.name(), n);
        EXPECT_EQ(m.table().size(), n == "greyscale" ? 2u : 256u) << n;
        for (const auto& c : m.table()) {
            for (int k = 0; k < 3; ++k) {
                EXPECT_GE(c[k], 0.0f) << n;
                EXPECT_LE(c[k], 1.0f) << n;
            }
        }
    }
}

TEST(ColorMap, PublishedAnchorValues) {
    const auto v = ColorMap::named("viridis").table();
    EXPECT_FLOAT_EQ(v[0].x, 0.267004f);
    EXPECT_FLOAT_EQ(v[0].y, 0.004874f);
    EXPECT_FLOAT_EQ(v[0].z, 0.329415f);
    EXPECT_FLOAT_EQ(v[255].x, 0.993248f);
    EXPECT_FLOAT_EQ(v[255].y, 0.906157f);
    EXPECT_FLOAT_EQ(v[255].z, 0.143936f);
    const auto p = ColorMap::named("plasma").table();
    EXPECT_FLOAT_EQ(p[0].x, 0.050383f);
    EXPECT_FLOAT_EQ(p[0].y, 0.029803f);
    EXPECT_FLOAT_EQ(p[0].z, 0.527975f);
    EXPECT_FLOAT_EQ(p[255].x, 0.940015f);
    EXPECT_FLOAT_EQ(p[255].y, 0.975158f);
    EXPECT_FLOAT_EQ(p[255].z, 0.131326f);
    const auto t = ColorMap::named("turbo").table();
    EXPECT_FLOAT_EQ(t[0].x, 0.18995f);
    EXPECT_FLOAT_EQ(t[0].y, 0.07176f);
    EXPECT_FLOAT_EQ(t[0].z, 0.23217f);
    EXPECT_FLOAT_EQ(t[255].x, 0.4796f);
    EXPECT_FLOAT_EQ(t[255].y, 0.01583f);
    EXPECT_FLOAT_EQ(t[255].z, 0.01055f);
    // Moreland's cool-to-warm end points.
    const auto c = ColorMap::named("coolwarm").table();
    EXPECT_FLOAT_EQ(c[0].x, 0.2298057f);
    EXPECT_FLOAT_EQ(c[0].y, 0.298717966f);
    EXPECT_FLOAT_EQ(c[0].z, 0.753683153f);
    EXPECT_FLOAT_EQ(c[255].x, 0.705673158f);
    EXPECT_FLOAT_EQ(c[255].y, 0.01555616f);
    EXPECT_FLOAT_EQ(c[255].z, 0.150232812f);
}

TEST(ColorMap, EndPointsAndMidPointsAreTheTable) {
    for (const auto& n : ColorMap::names()) {
        const auto& m = ColorMap::named(n);
        const auto tab = m.table();
        const auto last = tab.size() - 1;
        expect_vec_eq(m.sample_srgb(0.0f), tab[0]);
        expect_vec_eq(m.sample_srgb(1.0f), tab[last]);
        // Every entry i sits at t = i / (n - 1).
        for (std::size_t i = 0; i <= last; ++i) {
            const float t = static_cast<float>(i) / static_cast<float>(last);
            const auto s = m.sample_srgb(t);
            for (int k = 0; k < 3; ++k) {
                EXPECT_NEAR(s[k], tab[i][k], 1e-6f) << n << " entry " << i;
            }
        }
    }
    const auto& v = ColorMap::named("viridis");
    const auto tab = v.table();
    expect_vec_eq(v.sample_srgb(0.5f), tab[127] * 0.5f + tab[128] * 0.5f);
    const auto& g = ColorMap::named("greyscale");
    expect_vec_eq(g.sample_srgb(0.25f), glm::vec3(0.25f));
}

TEST(ColorMap, OutOfRangeAndNanAreClamped) {
    const auto& v = ColorMap::named("viridis");
    const auto tab = v.table();
    expect_vec_eq(v.sample_srgb(-3.0f), tab[0]);
    expect_vec_eq(v.sample_srgb(7.0f), tab[255]);
    expect_vec_eq(v.sample_srgb(std::numeric_limits<float>::quiet_NaN()), tab[0]);
    expect_vec_eq(v.sample_srgb(-std::numeric_limits<float>::infinity()), tab[0]);
    expect_vec_eq(v.sample_srgb(std::numeric_limits<float>::infinity()), tab[255]);
}

TEST(ColorMap, SampleLinearDecodesEachChannel) {
    const auto& m = ColorMap::named("plasma");
    for (float t : {0.0f, 0.1f, 0.37f, 0.5f, 0.99f, 1.0f}) {
        const auto s = m.sample_srgb(t);
        const auto l = m.sample_linear(t);
        for (int k = 0; k < 3; ++k) {
            EXPECT_EQ(l[k], srgb_to_linear(s[k]));
        }
    }
}

TEST(ColorMap, ViridisLightnessRisesMonotonically) {
    // Relative luminance of the linear colour; viridis is designed to rise in lightness.
    const auto tab = ColorMap::named("viridis").table();
    double previous = -1.0;
    for (const auto& c : tab) {
        const double y = 0.2126 * srgb_to_linear(c.x) + 0.7152 * srgb_to_linear(c.y) +
                         0.0722 * srgb_to_linear(c.z);
        EXPECT_GT(y, previous);
        previous = y;
    }
}

TEST(ColorMap, UnknownNameListsTheValidOnes) {
    try {
        (void)ColorMap::named("jet");
        FAIL() << "no exception";
    } catch (const ValueError& e) {
        const std::string text = e.what();
        EXPECT_NE(text.find("'jet'"), std::string::npos) << text;
        for (const auto& n : ColorMap::names()) {
            EXPECT_NE(text.find(n), std::string::npos) << text;
        }
    }
    EXPECT_THROW(ColorMap("tiny", {glm::vec3(0.0f)}), ValueError);
}

TEST(Srgb, TransferFunctionsFollowTheStandard) {
    EXPECT_EQ(srgb_to_linear(0.0f), 0.0f);
    EXPECT_EQ(srgb_to_linear(1.0f), 1.0f);
    EXPECT_EQ(linear_to_srgb(0.0f), 0.0f);
    EXPECT_FLOAT_EQ(linear_to_srgb(1.0f), 1.0f);
    // Linear segment below the thresholds.
    EXPECT_FLOAT_EQ(srgb_to_linear(0.04f), 0.04f / 12.92f);
    EXPECT_FLOAT_EQ(linear_to_srgb(0.003f), 0.003f * 12.92f);
    // Power segment: 0.5 encoded is 0.2140411 linear; 0.5 linear is 0.7353570 encoded.
    EXPECT_NEAR(srgb_to_linear(0.5f), 0.21404114f, 1e-7f);
    EXPECT_NEAR(linear_to_srgb(0.5f), 0.73535698f, 1e-7f);
    // Inputs are clamped.
    EXPECT_EQ(srgb_to_linear(-1.0f), 0.0f);
    EXPECT_EQ(srgb_to_linear(2.0f), 1.0f);
    EXPECT_EQ(linear_to_srgb(5.0f), linear_to_srgb(1.0f));
    EXPECT_EQ(linear_to_srgb(std::numeric_limits<float>::quiet_NaN()), 0.0f);
}

TEST(Srgb, RoundTrip) {
    for (int i = 0; i <= 1000; ++i) {
        const float c = static_cast<float>(i) / 1000.0f;
        EXPECT_NEAR(linear_to_srgb(srgb_to_linear(c)), c, 2e-7f) << c;
        EXPECT_NEAR(srgb_to_linear(linear_to_srgb(c)), c, 2e-7f) << c;
    }
    // Every 8-bit code survives decode, encode and rounding.
    for (int v = 0; v < 256; ++v) {
        const float c = static_cast<float>(v) / 255.0f;
        EXPECT_EQ(std::lround(linear_to_srgb(srgb_to_linear(c)) * 255.0f), v);
    }
}

}  // namespace
}  // namespace granary::render
