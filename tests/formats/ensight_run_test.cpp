// EnsightRun: the step index over several time sets, single-file transient files, moving meshes
// with change_coords_only, and clear errors for missing files and steps.
#include "formats/ensight/ensight_run.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "formats/ensight/geometry_writer.h"
#include "tests/support/scratch.h"

namespace fs = std::filesystem;

namespace granary::ensight {
namespace {

using ::testing::HasSubstr;

const fs::path kSamples = GRANARY_SAMPLES_DIR;

Part plate(float shift, bool with_elements) {
    Part p;
    p.number = 1;
    p.name = "plate";
    p.x = {0.0f + shift, 1.0f + shift, 1.0f + shift, 0.0f + shift};
    p.y = {0.0f, 0.0f, 1.0f, 1.0f};
    p.z = {0.0f, 0.0f, 0.0f, 0.0f};
    if (with_elements) {
        p.blocks.push_back({ElementType::quad4, {0, 1, 2, 3}, {}, {}, {}});
    }
    return p;
}

TEST(EnsightRun, MovingMeshWithChangeCoordsOnlyTakesElementsFromTheConnectivityStep) {
    const auto dir = testing::scratch_path("moving");
    fs::create_directories(dir);
    const WriteOptions o{Dialect::gold, Encoding::c_binary, ByteOrder::big, IdMode::off,
                         IdMode::off};
    // Step 0 holds the elements; steps 1 and 2 only the moved coordinates.
    write_geometry(dir / "mesh.000.geo", std::vector<Part>{plate(0.0f, true)}, o, "step 0");
    write_geometry(dir / "mesh.001.geo", std::vector<Part>{plate(0.5f, false)}, o, "step 1");
    write_geometry(dir / "mesh.002.geo", std::vector<Part>{plate(1.0f, false)}, o, "step 2");
    std::ofstream(dir / "mesh.case") << "FORMAT\ntype: ensight gold\nGEOMETRY\n"
                                        "model: 1 mesh.***.geo change_coords_only 0\n"
                                        "TIME\ntime set: 1\nnumber of steps: 3\n"
                                        "filename start number: 0\nfilename increment: 1\n"
                                        "time values: 0 0.1 0.2\n";
    const auto run = EnsightRun::open(dir / "mesh.case");
    ASSERT_EQ(run.step_count(), 3u);
    EXPECT_EQ(run.byte_order(), ByteOrder::big);
    const auto step2 = run.load(2);
    ASSERT_TRUE(step2.geometry);
    const auto& p = step2.geometry->parts.at(0);
    EXPECT_EQ(p.x, (std::vector<float>{1.0f, 2.0f, 2.0f, 1.0f}));
    ASSERT_EQ(p.blocks.size(), 1u);
    EXPECT_EQ(p.blocks[0].connectivity, (std::vector<std::int32_t>{0, 1, 2, 3}));
}

TEST(EnsightRun, StepsAreTheUnionOfTheTimeSetsInUse) {
    if (!fs::exists(kSamples)) {
        GTEST_SKIP() << "the samples folder " << kSamples << " is absent";
    }
    // LShape: geometry in time set 2 (one step), displacement in time set 1 (11 steps), both
    // single-file transient.
    const auto run = EnsightRun::open(kSamples / "vtkdata-misc/LShape.case");
    ASSERT_EQ(run.step_count(), 11u);
    EXPECT_DOUBLE_EQ(run.times().front(), 0.0);
    EXPECT_DOUBLE_EQ(run.times().back(), 1.0);
    const auto first = run.load(0);
    const auto last = run.load(10);
    ASSERT_TRUE(first.geometry && last.geometry);
    EXPECT_EQ(first.geometry->parts.size(), 5u);
    EXPECT_EQ(first.geometry->parts[0].x, last.geometry->parts[0].x);  // one geometry
    ASSERT_EQ(last.variables.size(), 1u);
    EXPECT_NE(first.variables[0].part_values[0], last.variables[0].part_values[0]);
}

TEST(EnsightRun, SingleFileTransientStepsAreIndexed) {
    if (!fs::exists(kSamples)) {
        GTEST_SKIP() << "the samples folder " << kSamples << " is absent";
    }
    for (const char* name : {"vtkdata-blow/blow1_ascii.case", "vtkdata-blow/blow1_bin.case",
                             "vtkdata-blow/blow3_bin.case"}) {
        const auto run = EnsightRun::open(kSamples / name);
        ASSERT_EQ(run.step_count(), 2u) << name;
        const auto a = run.load(0);
        const auto b = run.load(1);
        ASSERT_TRUE(a.geometry && b.geometry) << name;
        std::size_t cells = 0;
        for (const auto& blk : b.geometry->parts.at(0).blocks) {
            cells += blk.element_count();
        }
        EXPECT_EQ(cells, 129u + 928u) << name;
        EXPECT_NE(a.geometry->parts[0].x, b.geometry->parts[0].x) << name << ": the mesh moves";
    }
}

TEST(EnsightRun, NamesTheMissingFileAndRefusesStepsOutOfRange) {
    const auto dir = testing::scratch_path("missing");
    fs::create_directories(dir);
    const WriteOptions o{Dialect::gold, Encoding::c_binary, ByteOrder::little, IdMode::off,
                         IdMode::off};
    write_geometry(dir / "m.000.geo", std::vector<Part>{plate(0.0f, true)}, o, "step 0");
    std::ofstream(dir / "m.case") << "FORMAT\ntype: ensight gold\nGEOMETRY\n"
                                     "model: 1 m.***.geo\nTIME\ntime set: 1\n"
                                     "number of steps: 2\nfilename start number: 0\n"
                                     "filename increment: 1\ntime values: 0 1\n";
    try {
        (void)EnsightRun::open(dir / "m.case");
        FAIL() << "no error";
    } catch (const IoError& e) {
        EXPECT_THAT(e.full_message(), HasSubstr("m.001.geo"));
        EXPECT_THAT(e.full_message(), HasSubstr("line 4"));
    }
    write_geometry(dir / "m.001.geo", std::vector<Part>{plate(1.0f, true)}, o, "step 1");
    const auto run = EnsightRun::open(dir / "m.case");
    EXPECT_THROW((void)run.load(2), ValueError);
    // A damaged step file: the error names the step, the file and the byte.
    const auto size = fs::file_size(dir / "m.001.geo");
    fs::resize_file(dir / "m.001.geo", size - 7);
    try {
        (void)run.load(1);
        FAIL() << "no error";
    } catch (const FormatError& e) {
        EXPECT_THAT(e.full_message(), HasSubstr("reading step 1 (t = 1)"));
        EXPECT_THAT(e.full_message(), HasSubstr("m.001.geo, byte"));
    }
}

}  // namespace
}  // namespace granary::ensight
