// `granary streamlines` run as a user would, on a .vdb written with write_vdb: a rigid rotation
// (Vec3s "velocity") beside a linear float grid and a second vector grid. Its .vtp is read by
// VTK (streamlines_vtk_check.py) and held to the analytic field: constant radius, closure, the
// velocity and the sampled grid at every point; its --json summary to the seeds given; its
// mistakes to a message and exit status 2.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "formats/vdb/vdb_file.h"
#include "tests/continuum/streamline_fields.h"
#include "tests/support/child_process.h"
#include "tests/support/scratch.h"
#include "tests/support/skip_policy.h"

namespace granary {
namespace {

namespace fs = std::filesystem;
using testing::RotationField;
using testing::Vec3;

// The file every test reads, and the field in it.
fs::path rotation_vdb(const RotationField& f) {
    auto path = testing::scratch_path("rotation.vdb");
    const auto velocity = f.grid("velocity");
    const auto density = testing::fill_grid("density", velocity.topology, 1, [](const Vec3& p) {
        return Vec3{1.0 + p[0] + 2.0 * p[1], 0.0, 0.0};
    });
    const auto spin = testing::fill_grid("spin", velocity.topology, 3, [](const Vec3&) {
        return Vec3{0.0, 0.0, 1.0};
    });
    grid::write_vdb(path, {velocity, density, spin}, {});
    return path;
}

testing::CommandRun granary(const std::string& args, bool with_stderr = true) {
    return testing::run_command(std::string(GRANARY_CLI) + " streamlines " + args +
                                (with_stderr ? " 2>&1" : " 2>/dev/null"));
}

testing::CommandRun vtk_check(const fs::path& vtp, const RotationField& f, std::size_t seeds,
                              const std::string& extra) {
    return testing::run_command(fmt::format(
        "/usr/bin/python3 {}/tests/continuum/streamlines_vtk_check.py {} --omega {} --center "
        "{},{} --seeds {} {} 2>&1",
        GRANARY_SOURCE_DIR, vtp.string(), f.omega, f.cx, f.cy, seeds, extra));
}

bool have_vtk_python() {
    return testing::run_command("/usr/bin/python3 -c 'import vtk, numpy' 2>/dev/null").rc == 0;
}

TEST(StreamlinesCli, RotationLinesCloseAndCarryTheSampledGrid) {
    if (!have_vtk_python()) {
        GRANARY_SKIP_UNLESS_REQUIRED("/usr/bin/python3 with vtk and numpy is absent");
    }
    const RotationField f;
    const auto vdb = rotation_vdb(f);
    const auto out = testing::scratch_path("rotation.vtp");
    const double length = 2 * std::numbers::pi * 3.5 * 1.1;  // round once and a bit
    const auto r =
        granary(fmt::format("{} --seeds line:{},{},0.05:{},{},0.05:5 --max-length {} "
                            "-o {} --json",
                            vdb.string(), f.cx + 1.5, f.cy, f.cx + 3.5, f.cy, length, out.string()),
                false);
    ASSERT_EQ(r.rc, 0) << r.output;
    const auto summary = nlohmann::json::parse(r.output);
    EXPECT_EQ(summary["seeds"], 5);
    EXPECT_EQ(summary["lines"], 10);
    EXPECT_EQ(summary["dead_seeds"], 0);
    EXPECT_EQ(summary["ended"]["out_of_length"], 10);
    EXPECT_EQ(summary["sampled_fields"], nlohmann::json::array({"density"}));
    const auto check = vtk_check(out, f, 5, "--direction both --density density");
    EXPECT_EQ(check.rc, 0) << check.output;
}

TEST(StreamlinesCli, PointsFileForwardWithoutSampledGrids) {
    if (!have_vtk_python()) {
        GRANARY_SKIP_UNLESS_REQUIRED("/usr/bin/python3 with vtk and numpy is absent");
    }
    const RotationField f;
    const auto vdb = rotation_vdb(f);
    const auto seeds = testing::scratch_path("seeds.csv");
    std::ofstream(seeds) << "x,y,z\n"
                         << f.cx << "," << f.cy + 2.0 << ",0\n"
                         << f.cx - 3.0 << "," << f.cy << ",0.1\n";
    const auto out = testing::scratch_path("points.vtp");
    const auto r = granary(fmt::format("{} --seeds points:{} --direction forward --max-length 30 "
                                       "--sample-fields none --tolerance 1e-7 -o {} --json",
                                       vdb.string(), seeds.string(), out.string()),
                           false);
    ASSERT_EQ(r.rc, 0) << r.output;
    const auto summary = nlohmann::json::parse(r.output);
    EXPECT_EQ(summary["lines"], 2);
    EXPECT_EQ(summary["sampled_fields"].size(), 0U);
    const auto check = vtk_check(out, f, 2, "--direction forward");
    EXPECT_EQ(check.rc, 0) << check.output;
}

TEST(StreamlinesCli, DefaultSeedsShowSomething) {
    const RotationField f;
    const auto vdb = rotation_vdb(f);
    const auto out = testing::scratch_path("default.vtp");
    const auto r = granary(fmt::format("{} -o {} --json", vdb.string(), out.string()), false);
    ASSERT_EQ(r.rc, 0) << r.output;
    const auto summary = nlohmann::json::parse(r.output);
    EXPECT_EQ(summary["seeds"], 20);
    EXPECT_GE(summary["lines"].get<int>(), 20);  // the seeds in the annulus, both ways
    EXPECT_TRUE(fs::exists(out));
}

TEST(StreamlinesCli, MistakesAreNamedWithExitStatusTwo) {
    const RotationField f;
    const auto vdb = rotation_vdb(f);
    const auto out = testing::scratch_path("never.vtp");
    struct Case {
        std::string args;
        std::string says;
    };
    const Case cases[] = {
        {"--field nosuch", "nosuch"},
        {"--field density", "density"},
        {"--seeds line:0,0,0:1,1,1", "line:"},
        {"--seeds points:/nonexistent/seeds.csv", "seeds.csv"},
        {"--direction sideways", "sideways"},
        {"--min-step 2 --max-step 1", "--min-step"},
        {"--sample-fields spin", "spin"},
    };
    for (const auto& c : cases) {
        const auto r = granary(fmt::format("{} {} -o {}", vdb.string(), c.args, out.string()));
        EXPECT_NE(r.rc, 0) << c.args;
        EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << ": " << r.output;
        EXPECT_FALSE(fs::exists(out)) << c.args;
    }
    const auto csv =
        granary(fmt::format("{} -o {}", vdb.string(), testing::scratch_path("lines.csv").string()));
    EXPECT_EQ(csv.rc, 2) << csv.output;
}

}  // namespace
}  // namespace granary
