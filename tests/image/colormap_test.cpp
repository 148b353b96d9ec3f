// Colour maps: the tables as published, the one sampling rule, and the sRGB functions.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"
#include "scene/colormap.h"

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

void expect_entry(const ColorMap& m, std::size_t i, const glm::vec3& published, float tolerance) {
    const auto tab = m.table();
    ASSERT_LT(i, tab.size());
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(tab[i][k], published[k], tolerance) << m.name() << " entry " << i << "." << k;
    }
}

TEST(ColorMap, PublishedEntriesAcrossEachTable) {
    // Entries 64, 128 and 192 as matplotlib publishes them (lib/matplotlib/_cm_listed.py), so
    // that an entry wrong anywhere inside a table, not only at its ends, is caught.
    constexpr float kListed = 1e-7f;  // the published six decimals, read into a float
    const auto& v = ColorMap::named("viridis");
    expect_entry(v, 64, {0.229739f, 0.322361f, 0.545706f}, kListed);
    expect_entry(v, 128, {0.127568f, 0.566949f, 0.550556f}, kListed);
    expect_entry(v, 192, {0.369214f, 0.788888f, 0.382914f}, kListed);
    const auto& p = ColorMap::named("plasma");
    expect_entry(p, 64, {0.494877f, 0.011990f, 0.657865f}, kListed);
    expect_entry(p, 128, {0.798216f, 0.280197f, 0.469538f}, kListed);
    expect_entry(p, 192, {0.973416f, 0.585761f, 0.251540f}, kListed);
    const auto& t = ColorMap::named("turbo");
    expect_entry(t, 64, {0.15844f, 0.73551f, 0.92305f}, kListed);
    expect_entry(t, 128, {0.64362f, 0.98999f, 0.23356f}, kListed);
    expect_entry(t, 192, {0.98360f, 0.49291f, 0.12849f}, kListed);
    // coolwarm is published as Moreland's control points every 1/32 (matplotlib's _cm.py);
    // entry i is their linear interpolation at i / 255, worked out by hand: e.g. red at 128/255
    // lies between (0.5, 0.865395197) and (0.53125, 0.897787179), 0.0627 of the way.
    const auto& c = ColorMap::named("coolwarm");
    expect_entry(c, 64, {0.55431187f, 0.690097011f, 0.995515548f}, 1e-6f);
    expect_entry(c, 128, {0.867427635f, 0.8643766f, 0.862602462f}, 1e-6f);
    expect_entry(c, 192, {0.956653211f, 0.598033823f, 0.477302292f}, 1e-6f);
}

TEST(ColorMap, BetweenEntriesIsTheHandComputedInterpolation) {
    // A quarter of the way from viridis entry 127 (0.128729, 0.563265, 0.551229) to entry 128
    // (0.127568, 0.566949, 0.550556), and from plasma entry 40 (0.35015, 0.004382, 0.646298) to
    // 41 (0.356359, 0.003798, 0.64781); linear values by the sRGB decoding ((c + 0.055) /
    // 1.055)^2.4, or c / 12.92 at and below 0.04045 (plasma's green).
    const auto& v = ColorMap::named("viridis");
    const float tv = 127.25f / 255.0f;
    const glm::vec3 v_srgb(0.12843875f, 0.564186f, 0.55106075f);
    const glm::vec3 v_linear(0.0150166374f, 0.278333067f, 0.264382606f);
    const auto& p = ColorMap::named("plasma");
    const float tp = 40.25f / 255.0f;
    const glm::vec3 p_srgb(0.35170225f, 0.004236f, 0.646676f);
    const glm::vec3 p_linear(0.101498092f, 0.000327863777f, 0.375769901f);
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(v.sample_srgb(tv)[k], v_srgb[k], 1e-6f) << k;
        EXPECT_NEAR(v.sample_linear(tv)[k], v_linear[k], 1e-6f) << k;
        EXPECT_NEAR(p.sample_srgb(tp)[k], p_srgb[k], 1e-6f) << k;
        EXPECT_NEAR(p.sample_linear(tp)[k], p_linear[k], 1e-6f) << k;
    }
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
