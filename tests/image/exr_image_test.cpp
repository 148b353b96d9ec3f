// EXR files keep a framebuffer bit for bit; damaged and foreign files fail with the file named.
#include <gtest/gtest.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>

#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>

#include "core/error.h"
#include "formats/image/exr_image.h"
#include "scene/framebuffer.h"
#include "tests/support/scratch.h"

namespace granary::image {
namespace {

using render::Framebuffer;
namespace fs = std::filesystem;

Framebuffer random_framebuffer(int w, int h, std::uint32_t seed) {
    Framebuffer fb(w, h);
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    for (auto& v : fb.rgba) {
        v = unit(rng) * 2.0f - 0.25f;  // outside [0, 1] too: EXR is not clamped
    }
    for (std::size_t i = 0; i < fb.pixel_count(); ++i) {
        if (rng() % 4 == 0) {
            continue;  // background: +inf depth, no object, id 0
        }
        fb.depth[i] = unit(rng) * 100.0f;
        fb.object[i] = static_cast<std::uint32_t>(1 + rng() % 7);
        fb.id[i] = rng();  // full 64 bits
    }
    fb.id[0] = std::numeric_limits<std::uint64_t>::max();
    fb.object[0] = std::numeric_limits<std::uint32_t>::max();
    fb.depth.back() = std::numeric_limits<float>::denorm_min();
    fb.rgba.back() = -0.0f;
    fb.scene_diagonal = 3.4641016f;
    return fb;
}

void expect_bit_exact(const Framebuffer& a, const Framebuffer& b) {
    ASSERT_EQ(a.width, b.width);
    ASSERT_EQ(a.height, b.height);
    EXPECT_EQ(std::bit_cast<std::uint32_t>(a.scene_diagonal),
              std::bit_cast<std::uint32_t>(b.scene_diagonal));
    ASSERT_EQ(a.rgba.size(), b.rgba.size());
    for (std::size_t i = 0; i < a.rgba.size(); ++i) {
        ASSERT_EQ(std::bit_cast<std::uint32_t>(a.rgba[i]), std::bit_cast<std::uint32_t>(b.rgba[i]))
            << "rgba " << i;
    }
    for (std::size_t i = 0; i < a.pixel_count(); ++i) {
        ASSERT_EQ(std::bit_cast<std::uint32_t>(a.depth[i]),
                  std::bit_cast<std::uint32_t>(b.depth[i]))
            << "depth " << i;
        ASSERT_EQ(a.object[i], b.object[i]) << "object " << i;
        ASSERT_EQ(a.id[i], b.id[i]) << "id " << i;
    }
}

std::string message_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.full_message();
    }
    return "(no exception)";
}

TEST(Exr, RoundTripIsBitExact) {
    for (const auto& [w, h] : {std::pair{1, 1}, std::pair{37, 23}, std::pair{256, 128}}) {
        const auto fb = random_framebuffer(w, h, static_cast<std::uint32_t>(w * 1000 + h));
        const auto path = testing::scratch_path("frame.exr").string();
        write_exr(path, fb);
        const auto back = read_exr(path);
        expect_bit_exact(fb, back);
    }
}

TEST(Exr, BackgroundKeepsInfiniteDepth) {
    Framebuffer fb(4, 3);
    const auto path = testing::scratch_path("empty.exr").string();
    write_exr(path, fb);
    const auto back = read_exr(path);
    for (float d : back.depth) {
        EXPECT_EQ(d, std::numeric_limits<float>::infinity());
    }
    EXPECT_EQ(back.scene_diagonal, 0.0f);
}

TEST(Exr, WritingReplacesAtomicallyAndLeavesNoTemporary) {
    const auto path = testing::scratch_path("frame.exr");
    write_exr(path.string(), random_framebuffer(8, 8, 1));
    write_exr(path.string(), random_framebuffer(16, 4, 2));
    EXPECT_EQ(read_exr(path.string()).width, 16);
    std::size_t files = 0;
    for (const auto& e : fs::directory_iterator(path.parent_path())) {
        (void)e;
        ++files;
    }
    EXPECT_EQ(files, 1u);
}

TEST(Exr, EmptyOrInconsistentFramebufferIsAValueError) {
    const auto path = testing::scratch_path("bad.exr").string();
    EXPECT_THROW(write_exr(path, Framebuffer{}), ValueError);
    auto fb = random_framebuffer(4, 4, 3);
    fb.id.pop_back();
    EXPECT_THROW(write_exr(path, fb), ValueError);
    EXPECT_FALSE(fs::exists(path));
}

TEST(Exr, MissingFileIsAnIoError) {
    const auto path = testing::scratch_path("absent.exr").string();
    EXPECT_THROW((void)read_exr(path), IoError);
    EXPECT_NE(message_of([&] { (void)read_exr(path); }).find(path), std::string::npos);
}

TEST(Exr, UnwritableFolderIsAnIoError) {
    const auto path = testing::scratch_path("no-such-folder/frame.exr").string();
    EXPECT_THROW(write_exr(path, random_framebuffer(2, 2, 4)), IoError);
}

TEST(Exr, NotAnExrFileNamesTheFile) {
    const auto path = testing::scratch_path("picture.exr").string();
    std::ofstream(path) << "P3 1 1 255 0 0 0\n";
    const auto text = message_of([&] { (void)read_exr(path); });
    EXPECT_NE(text.find(path), std::string::npos) << text;
    EXPECT_NE(text.find("not an OpenEXR file"), std::string::npos) << text;
    EXPECT_THROW((void)read_exr(path), FormatError);
}

TEST(Exr, TruncatedFileIsAFormatError) {
    const auto good = testing::scratch_path("good.exr").string();
    write_exr(good, random_framebuffer(64, 64, 5));
    const auto size = fs::file_size(good);
    const auto cut = testing::scratch_path("cut.exr").string();
    fs::copy_file(good, cut);
    fs::resize_file(cut, size / 2);
    const auto text = message_of([&] { (void)read_exr(cut); });
    EXPECT_NE(text.find(cut), std::string::npos) << text;
    EXPECT_THROW((void)read_exr(cut), FormatError);
}

TEST(Exr, MissingChannelIsNamed) {
    // An ordinary colour-only EXR, as other programs write them.
    const auto path = testing::scratch_path("rgb.exr").string();
    {
        const int w = 3;
        const int h = 2;
        std::vector<float> rgb(static_cast<std::size_t>(w * h * 3), 0.5f);
        Imf::Header header(w, h);
        header.channels().insert("R", Imf::Channel(Imf::FLOAT));
        header.channels().insert("G", Imf::Channel(Imf::FLOAT));
        header.channels().insert("B", Imf::Channel(Imf::FLOAT));
        Imf::FrameBuffer slices;
        const char* names[] = {"R", "G", "B"};
        for (std::size_t c = 0; c < 3; ++c) {
            slices.insert(names[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(&rgb[c]),
                                               3 * sizeof(float), 3 * sizeof(float) * w));
        }
        Imf::OutputFile file(path.c_str(), header);
        file.setFrameBuffer(slices);
        file.writePixels(h);
    }
    const auto text = message_of([&] { (void)read_exr(path); });
    EXPECT_NE(text.find(path), std::string::npos) << text;
    EXPECT_NE(text.find("no channel 'A'"), std::string::npos) << text;
    EXPECT_THROW((void)read_exr(path), FormatError);
}

}  // namespace
}  // namespace granary::image
