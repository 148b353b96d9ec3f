// `granary compare` run as a user would, on EXR files written here.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "formats/image/exr_image.h"
#include "scene/framebuffer.h"
#include "tests/support/child_process.h"
#include "tests/support/scratch.h"

namespace granary::image {
namespace {

using render::Framebuffer;

testing::CommandRun granary(const std::string& args, bool with_stderr = true) {
    return testing::run_command(std::string(GRANARY_BINARY) + " " + args +
                                (with_stderr ? " 2>&1" : " 2>/dev/null"));
}

// 40 × 25 pixels, all covered by object 1 with id = index; mid grey; scene diagonal 2.
Framebuffer frame() {
    Framebuffer fb(40, 25);
    for (std::size_t i = 0; i < fb.pixel_count(); ++i) {
        fb.object[i] = 1;
        fb.id[i] = i;
        fb.depth[i] = 1.0f;
        for (std::size_t c = 0; c < 3; ++c) {
            fb.rgba[4 * i + c] = 0.2f;
        }
        fb.rgba[4 * i + 3] = 1.0f;
    }
    fb.scene_diagonal = 2.0f;
    return fb;
}

std::string write(const std::string& name, const Framebuffer& fb) {
    const auto path = testing::scratch_path(name).string();
    write_exr(path, fb);
    return path;
}

TEST(CompareCommand, IdenticalFilesPass) {
    const auto a = write("a.exr", frame());
    const auto b = write("b.exr", frame());
    const auto r = granary("compare " + a + " " + b);
    EXPECT_EQ(r.rc, 0) << r.output;
    EXPECT_NE(r.output.find("passed"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("identical"), std::string::npos) << r.output;
}

TEST(CompareCommand, ThresholdFailureExitsOne) {
    auto shifted = frame();
    for (std::size_t i = 0; i < 10; ++i) {
        shifted.id[i * 97] += 5000;
    }
    const auto a = write("a.exr", frame());
    const auto b = write("b.exr", shifted);
    auto r = granary("compare " + a + " " + b);
    EXPECT_EQ(r.rc, 1) << r.output;
    EXPECT_NE(r.output.find("1.000 %"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("FAIL"), std::string::npos) << r.output;
    r = granary("compare " + a + " " + b + " --max-id-mismatch 0.01");
    EXPECT_EQ(r.rc, 0) << r.output;
}

TEST(CompareCommand, JsonReport) {
    auto b_frame = frame();
    b_frame.depth[0] = 1.5f;  // 0.5 / scene size 2 = 0.25
    const auto a = write("a.exr", frame());
    const auto b = write("b.exr", b_frame);
    const auto r = granary("compare " + a + " " + b + " --json --max-depth-error 1", false);
    ASSERT_EQ(r.rc, 0) << r.output;
    const auto j = nlohmann::json::parse(r.output);
    EXPECT_EQ(j["passed"], true);
    EXPECT_EQ(j["width"], 40);
    EXPECT_EQ(j["covered_pixels"], 1000);
    EXPECT_EQ(j["id_mismatch_pixels"], 0);
    EXPECT_EQ(j["depth_error_max"], 0.25);
    EXPECT_EQ(j["scene_size"], 2.0);
    EXPECT_TRUE(j["psnr_db"].is_null());  // identical colour
    EXPECT_EQ(j["thresholds"]["max_depth_p99"], 1.0);
    EXPECT_TRUE(j["failures"].empty());
    const auto sized = nlohmann::json::parse(
        granary("compare " + a + " " + b + " --json --scene-size 0.5", false).output);
    EXPECT_EQ(sized["depth_error_max"], 1.0);
    EXPECT_EQ(sized["depth_error_p99"], 0.0);  // one pixel in 1000 is past the 99th percentile
    EXPECT_EQ(sized["passed"], true);
}

TEST(CompareCommand, DiffPictureIsWritten) {
    auto shifted = frame();
    for (std::size_t i = 0; i < 6; ++i) {
        shifted.object[3 + 100 * i] = 2;  // 0.6 % > 0.5 %
    }
    const auto a = write("a.exr", frame());
    const auto b = write("b.exr", shifted);
    const auto diff = testing::scratch_path("diff.png").string();
    const auto r = granary("compare " + a + " " + b + " --diff " + diff);
    EXPECT_EQ(r.rc, 1) << r.output;
    std::ifstream in(diff, std::ios::binary);
    char magic[8] = {};
    in.read(magic, 8);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG");
}

TEST(CompareCommand, UsageAndFileErrors) {
    const auto a = write("a.exr", frame());
    Framebuffer other(41, 25);
    other.scene_diagonal = 1.0f;
    const auto c = write("c.exr", other);
    auto r = granary("compare " + a + " " + c);
    EXPECT_EQ(r.rc, 2) << r.output;
    EXPECT_NE(r.output.find("40 x 25"), std::string::npos) << r.output;

    r = granary("compare " + a);
    EXPECT_EQ(r.rc, 2) << r.output;
    r = granary("compare " + a + " " + a + " --max-id-mismatch 2");
    EXPECT_EQ(r.rc, 2) << r.output;

    const auto missing = testing::scratch_path("missing.exr").string();
    r = granary("compare " + a + " " + missing);
    EXPECT_EQ(r.rc, 1) << r.output;
    EXPECT_NE(r.output.find(missing), std::string::npos) << r.output;

    const auto text = testing::scratch_path("text.exr").string();
    std::ofstream(text) << "not an image\n";
    r = granary("compare " + text + " " + a);
    EXPECT_EQ(r.rc, 1) << r.output;
    EXPECT_NE(r.output.find("not an OpenEXR file"), std::string::npos) << r.output;

    r = granary("compare --help");
    EXPECT_EQ(r.rc, 0) << r.output;
    EXPECT_NE(r.output.find("--max-off-share"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace granary::image
