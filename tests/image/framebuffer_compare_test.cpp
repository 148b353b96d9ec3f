// Framebuffer comparison on hand-built framebuffers whose metrics are known exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"
#include "scene/colormap.h"
#include "scene/framebuffer_compare.h"

namespace granary::render {
namespace {

constexpr int kW = 40;
constexpr int kH = 25;  // 1000 pixels

// Every pixel covered by object 1 ("one sphere batch"), id = pixel index, depth 1, mid grey.
Framebuffer covered(float srgb_grey = 0.5f) {
    Framebuffer fb(kW, kH);
    const float linear = srgb_to_linear(srgb_grey);
    for (std::size_t i = 0; i < fb.pixel_count(); ++i) {
        fb.object[i] = 1;
        fb.id[i] = 1000 + i;
        fb.depth[i] = 1.0f;
        for (std::size_t c = 0; c < 3; ++c) {
            fb.rgba[4 * i + c] = linear;
        }
        fb.rgba[4 * i + 3] = 1.0f;
    }
    fb.scene_diagonal = 2.0f;
    return fb;
}

void set_code(Framebuffer& fb, std::size_t i, int code) {
    for (std::size_t c = 0; c < 3; ++c) {
        fb.rgba[4 * i + c] = srgb_to_linear(static_cast<float>(code) / 255.0f);
    }
}

TEST(Compare, IdenticalFramebuffersPass) {
    const auto a = covered();
    const auto r = compare_framebuffers(a, a, {});
    EXPECT_TRUE(r.passed);
    EXPECT_TRUE(r.failures.empty());
    EXPECT_EQ(r.width, kW);
    EXPECT_EQ(r.height, kH);
    EXPECT_EQ(r.covered_pixels, 1000u);
    EXPECT_EQ(r.id_mismatch_pixels, 0u);
    EXPECT_EQ(r.depth_pixels, 1000u);
    EXPECT_EQ(r.depth_error_max, 0.0);
    EXPECT_EQ(r.psnr_db, std::numeric_limits<double>::infinity());
    EXPECT_EQ(r.off_5_pixels, 0u);
    EXPECT_EQ(r.scene_size, 2.0);
}

TEST(Compare, IdsShiftedInTenOfAThousandPixelsIsOnePercent) {
    const auto a = covered();
    auto b = a;
    for (std::size_t i = 0; i < 10; ++i) {
        b.id[100 * i + 7] += 1;
    }
    const auto r = compare_framebuffers(a, b, {});
    EXPECT_EQ(r.id_mismatch_pixels, 10u);
    EXPECT_EQ(r.id_mismatch_share, 0.01);
    EXPECT_EQ(r.depth_pixels, 990u);
    EXPECT_FALSE(r.passed);
    ASSERT_EQ(r.failures.size(), 1u);
    EXPECT_NE(r.failures[0].find("id mismatch 1%"), std::string::npos) << r.failures[0];
    // Within a looser threshold it passes.
    CompareThresholds loose;
    loose.max_id_mismatch = 0.01;
    EXPECT_TRUE(compare_framebuffers(a, b, loose).passed);
}

TEST(Compare, SharesAreOfPixelsCoveredInEither) {
    auto a = covered();
    for (std::size_t i = 500; i < 1000; ++i) {
        a.object[i] = kNoObject;
        a.id[i] = 0;
        a.depth[i] = std::numeric_limits<float>::infinity();
    }
    auto b = a;
    for (std::size_t i = 500; i < 520; ++i) {
        b.object[i] = 1;  // covered only in b
        b.id[i] = 1000 + i;
        b.depth[i] = 1.0f;
    }
    b.object[3] = 2;  // covered in both, by another object
    const auto r = compare_framebuffers(a, b, {});
    EXPECT_EQ(r.covered_pixels, 520u);
    EXPECT_EQ(r.id_mismatch_pixels, 21u);
    EXPECT_DOUBLE_EQ(r.id_mismatch_share, 21.0 / 520.0);
    EXPECT_EQ(r.depth_pixels, 499u);
}

TEST(Compare, DepthErrorMaxAndNearestRankP99) {
    const auto a = covered();
    auto b = a;
    // Errors k 2^-20 (exact in float) for k = 0 … 999, scene size 1.
    for (std::size_t k = 0; k < 1000; ++k) {
        b.depth[(k * 7) % 1000] = 1.0f + std::ldexp(static_cast<float>(k), -20);
    }
    const auto r = compare_framebuffers(a, b, {}, 1.0);
    EXPECT_EQ(r.scene_size, 1.0);
    EXPECT_EQ(r.depth_error_max, std::ldexp(999.0, -20));
    EXPECT_EQ(r.depth_error_p99, std::ldexp(989.0, -20));  // the 990th smallest
    // 989 2^-20 = 9.4e-4 > 1e-4.
    EXPECT_FALSE(r.passed);
    ASSERT_EQ(r.failures.size(), 1u);
    EXPECT_NE(r.failures[0].find("depth error p99"), std::string::npos);
    // Relative to a scene ten times larger, the errors are ten times smaller.
    const auto big = compare_framebuffers(a, b, {}, 16.0);
    EXPECT_EQ(big.depth_error_p99, std::ldexp(989.0, -24));
    EXPECT_TRUE(big.passed);
}

TEST(Compare, InfiniteDepthOnOneSideIsAnInfiniteError) {
    const auto a = covered();
    auto b = a;
    b.depth[0] = std::numeric_limits<float>::infinity();
    const auto r = compare_framebuffers(a, b, {});
    EXPECT_EQ(r.depth_error_max, std::numeric_limits<double>::infinity());
    EXPECT_EQ(r.depth_error_p99, 0.0);  // one pixel in 1000 is past the 99th percentile
}

TEST(Compare, BlackAgainstWhiteInOnePercentIsTwentyDecibels) {
    Framebuffer a(kW, kH);  // black, uncovered
    auto b = a;
    for (std::size_t i = 0; i < 10; ++i) {
        set_code(b, 3 * i, 255);
    }
    const auto r = compare_framebuffers(a, b, {}, 1.0);
    // MSE = 10 pixels × 3 channels × 1² / 3000 = 0.01.
    EXPECT_NEAR(r.psnr_db, 20.0, 1e-12);
    EXPECT_EQ(r.off_5_pixels, 10u);
    EXPECT_EQ(r.off_5_share, 0.01);
    EXPECT_EQ(r.covered_pixels, 0u);
    EXPECT_EQ(r.id_mismatch_share, 0.0);
    EXPECT_FALSE(r.passed);
    EXPECT_EQ(r.failures.size(), 1u);  // PSNR; 1 % off is within the default 1 %
}

TEST(Compare, ConstantColourOffsetGivesItsPsnr) {
    const auto a = covered(0.4f);
    const auto b = covered(0.45f);
    const auto r = compare_framebuffers(a, b, {});
    // Every encoded channel off by 0.05: PSNR = -20 log10(0.05) = 26.0206 dB.
    EXPECT_NEAR(r.psnr_db, -20.0 * std::log10(0.05), 1e-3);
    EXPECT_EQ(r.off_5_pixels, 1000u);  // 0.05 × 255 = 12.75 codes
    EXPECT_EQ(r.failures.size(), 2u);
}

TEST(Compare, OffByFiveIsWithinOffBySixIsNot) {
    auto a = covered();
    auto b = a;
    set_code(a, 0, 100);
    set_code(b, 0, 105);
    set_code(a, 1, 100);
    set_code(b, 1, 106);
    set_code(a, 2, 0);
    set_code(b, 2, 5);
    set_code(a, 3, 250);
    set_code(b, 3, 255);
    const auto r = compare_framebuffers(a, b, {});
    EXPECT_EQ(r.off_5_pixels, 1u);
    EXPECT_EQ(r.off_5_share, 0.001);
}

TEST(Compare, SceneSizeComesFromEitherFramebuffer) {
    auto a = covered();
    auto b = a;
    a.scene_diagonal = 0.0f;
    b.scene_diagonal = 3.0f;
    EXPECT_EQ(compare_framebuffers(a, b, {}).scene_size, 3.0);
    EXPECT_EQ(compare_framebuffers(b, a, {}).scene_size, 3.0);
    EXPECT_EQ(compare_framebuffers(a, b, {}, 5.0).scene_size, 5.0);
    b.scene_diagonal = 0.0f;
    EXPECT_THROW((void)compare_framebuffers(a, b, {}), ValueError);
    EXPECT_THROW((void)compare_framebuffers(a, b, {}, -1.0), ValueError);
    EXPECT_THROW((void)compare_framebuffers(a, b, {}, std::nan("")), ValueError);
}

TEST(Compare, SizeMismatchIsAValueError) {
    const auto a = covered();
    Framebuffer b(kW, kH + 1);
    b.scene_diagonal = 1.0f;
    try {
        (void)compare_framebuffers(a, b, {});
        FAIL() << "no exception";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("40 x 25"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("40 x 26"), std::string::npos) << e.what();
    }
    EXPECT_THROW((void)diff_image_rgb8(a, b), ValueError);
    auto broken = a;
    broken.depth.pop_back();
    EXPECT_THROW((void)compare_framebuffers(a, broken, {}), ValueError);
}

TEST(Compare, DiffImageMarksIdsRedAndColourYellow) {
    const auto a = covered();
    auto b = a;
    b.id[10] += 1;
    set_code(b, 20, 255);  // 255 - 128 = 127 codes off
    set_code(b, 30, 131);  // 3 codes off: not marked
    const auto d = diff_image_rgb8(a, b);
    ASSERT_EQ(d.size(), 3000u);
    EXPECT_EQ(d[30], 255);
    EXPECT_EQ(d[31], 0);
    EXPECT_EQ(d[32], 0);
    EXPECT_EQ(d[60], 255);
    EXPECT_EQ(d[61], 255);
    EXPECT_EQ(d[62], 0);
    // Unmarked pixels are grey, the same for equal reference colours.
    EXPECT_EQ(d[90], d[91]);
    EXPECT_EQ(d[91], d[92]);
    EXPECT_EQ(d[90], d[0]);
    EXPECT_LT(d[0], 128);
}

}  // namespace
}  // namespace granary::render
