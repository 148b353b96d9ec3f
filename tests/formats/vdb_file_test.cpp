// .vdb files that OpenVDB's own Python module wrote (write_pyopenvdb_grids.py), read by
// formats/vdb: values at scattered and negative voxels, an active tile turned into voxels, a
// Vec3s grid, file metadata; grids Granary cannot take are refused with their names. And our
// own files round-trip.
#include "formats/vdb/vdb_file.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/support/child_process.h"
#include "tests/support/scratch.h"
#include "tests/support/skip_policy.h"

namespace granary::grid {
namespace {

const std::vector<Coord> kVoxels{{0, 0, 0}, {1, 2, 3},   {-1, -2, -3},
                                 {7, 8, 9}, {-9, 4, 17}, {100, -50, 3}};

std::filesystem::path pyopenvdb_file() {
    const auto path = testing::scratch_path("py.vdb");
    const auto run = testing::run_command(
        fmt::format("/usr/bin/python3 {}/tests/formats/write_pyopenvdb_grids.py {} 2>&1",
                    GRANARY_SOURCE_DIR, path.string()));
    EXPECT_EQ(run.rc, 0) << run.output;
    return path;
}

bool have_pyopenvdb() {
    return testing::run_command("/usr/bin/python3 -c 'import pyopenvdb' 2>/dev/null").rc == 0;
}

TEST(VdbFile, ReadsWhatOpenVdbsPythonModuleWrote) {
    if (!have_pyopenvdb()) {
        GRANARY_SKIP_UNLESS_REQUIRED("/usr/bin/python3 with pyopenvdb is absent");
    }
    const auto path = pyopenvdb_file();
    const auto f = read_vdb_grid(path, "linear");
    EXPECT_EQ(f.components, 1);
    EXPECT_DOUBLE_EQ(f.voxel_size(), 0.25);
    EXPECT_EQ(f.topology->active_voxel_count(), kVoxels.size() + 512);
    for (const auto& v : kVoxels) {
        EXPECT_TRUE(f.active(v[0], v[1], v[2]));
        EXPECT_EQ(f.voxel(v[0], v[1], v[2]), static_cast<float>(v[0] + 2 * v[1] + 3 * v[2]));
    }
    // The tile pyopenvdb's fill() made is voxels here, each active with the tile's value.
    for (int i = -16; i <= -9; ++i) {
        EXPECT_TRUE(f.active(i, -12, -9));
        EXPECT_EQ(f.voxel(i, -16, -13), 2.5f);
    }
    EXPECT_FALSE(f.active(-8, -12, -9));
    const auto v = read_vdb_grid(path, "velocity");
    ASSERT_EQ(v.components, 3);
    for (const auto& c : kVoxels) {
        for (int a = 0; a < 3; ++a) {
            EXPECT_EQ(v.voxel(c[0], c[1], c[2], a), static_cast<float>(c[a]));
        }
    }
    const auto meta = read_vdb_metadata(path);
    EXPECT_DOUBLE_EQ(meta.numbers.at("time"), 1.5);
    EXPECT_EQ(meta.integers.at("step"), 7);
    EXPECT_EQ(meta.strings.at("source"), "pyopenvdb");
    const auto listed = list_vdb(path);
    ASSERT_EQ(listed.size(), 4U);
}

TEST(VdbFile, RefusesGridsItCannotTakeNamingThem) {
    if (!have_pyopenvdb()) {
        GRANARY_SKIP_UNLESS_REQUIRED("/usr/bin/python3 with pyopenvdb is absent");
    }
    const auto path = pyopenvdb_file();
    const auto message = [&](const std::string& name) {
        try {
            (void)read_vdb_grid(path, name);
        } catch (const ValueError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message("shifted").find("uniform scale without offset"), std::string::npos);
    EXPECT_NE(message("flags").find("holds bool values"), std::string::npos);
    const auto missing = message("density");
    EXPECT_NE(missing.find("has no grid 'density'"), std::string::npos) << missing;
    EXPECT_NE(missing.find("linear"), std::string::npos) << missing;
    EXPECT_THROW((void)list_vdb(testing::scratch_path("absent.vdb")), IoError);
}

TEST(VdbFile, OurFilesRoundTrip) {
    const std::vector<Coord> origins{{0, 0, 0}, {-8, 16, 8}};
    std::vector<ActiveMask> masks(2);
    masks[0].set(leaf_offset(1, 2, 3));
    masks[1].set(leaf_offset(-8, 23, 15));
    const auto topology = std::make_shared<LeafTopology>(0.01, origins, masks);
    VoxelGrid s{.name = "s",
                .components = 1,
                .topology = topology,
                .values = std::vector<float>(2 * kLeafVoxels)};
    s.values[leaf_offset(1, 2, 3)] = 4.0f;
    s.values[kLeafVoxels + leaf_offset(-8, 23, 15)] = -1.0f;
    VoxelGrid u{.name = "u",
                .components = 3,
                .topology = topology,
                .values = std::vector<float>(2 * kLeafVoxels * 3)};
    u.values[3 * leaf_offset(1, 2, 3) + 2] = 9.0f;
    const auto path = testing::scratch_path("ours.vdb");
    write_vdb(path, {s, u}, {.strings = {{"kernel", "gaussian"}}, .numbers = {}, .integers = {}});
    const auto back = read_vdb_grid(path, "s");
    EXPECT_EQ(back.topology->active_voxel_count(), 2U);
    EXPECT_EQ(back.voxel(1, 2, 3), 4.0f);
    EXPECT_EQ(back.voxel(-8, 23, 15), -1.0f);
    EXPECT_EQ(read_vdb_grid(path, "u").voxel(1, 2, 3, 2), 9.0f);
    EXPECT_EQ(read_vdb_metadata(path).strings.at("kernel"), "gaussian");
    EXPECT_THROW(write_vdb(path, {s, s}, {}), ValueError);
    EXPECT_EQ(testing::folder_entries(path.parent_path()), std::vector<std::string>{"ours.vdb"});
}

}  // namespace
}  // namespace granary::grid
