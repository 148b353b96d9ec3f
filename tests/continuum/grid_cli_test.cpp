// `granary grid` run as a user would: a generated run converted to a store, coarse-grained to
// .vdb files that OpenVDB's own Python module reads and numpy recomputes from the particles
// VTK reads from `granary export` (grid_vdb_check.py); sequences, time windows, --json, errors.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "formats/vdb/vdb_file.h"
#include "tests/support/child_process.h"
#include "tests/support/scratch.h"
#include "tests/support/skip_policy.h"
#include "tools/generate/spouted_bed.h"

namespace granary::continuum {
namespace {

testing::CommandRun granary(const std::string& args) {
    return testing::run_command(std::string(GRANARY_CLI) + " " + args + " 2>&1");
}

// A small rigid-rotation run as a store, made once per test process.
const std::filesystem::path& rotating_store() {
    static const auto store = [] {
        const auto run = testing::scratch_path("run");
        const auto store_path = testing::scratch_path("bed.store");
        const auto g = granary(
            fmt::format("generate rigid-rotation {} --particles 3000 --steps 6", run.string()));
        EXPECT_EQ(g.rc, 0) << g.output;
        const auto c = granary(fmt::format("convert {}/rigid-rotation.case {} --quiet",
                                           run.string(), store_path.string()));
        EXPECT_EQ(c.rc, 0) << c.output;
        return store_path;
    }();
    return store;
}

TEST(GridCli, FilesThatOpenVdbsPythonReadsAndNumpyAgreesWith) {
    if (testing::run_command("/usr/bin/python3 -c 'import pyopenvdb, vtk, numpy' 2>/dev/null").rc !=
        0) {
        GRANARY_SKIP_UNLESS_REQUIRED("/usr/bin/python3 with pyopenvdb, vtk and numpy is absent");
    }
    const auto grid = testing::scratch_path("g.vdb");
    const auto particles = testing::scratch_path("p.vtp");
    const auto run =
        granary(fmt::format("grid {} --step 3 --voxel 0.004 --width 0.005 -o {} --quiet",
                            rotating_store().string(), grid.string()));
    ASSERT_EQ(run.rc, 0) << run.output;
    const auto e = granary(fmt::format("export {} --step 3 --surfaces off -o {} --quiet",
                                       rotating_store().string(), particles.string()));
    ASSERT_EQ(e.rc, 0) << e.output;
    const auto check = testing::run_command(fmt::format(
        "/usr/bin/python3 {}/tests/continuum/grid_vdb_check.py {} {} --density 2500 2>&1",
        GRANARY_SOURCE_DIR, grid.string(), particles.string()));
    ASSERT_EQ(check.rc, 0) << check.output;
    EXPECT_LT(nlohmann::json::parse(check.output)["worst_relative"].get<double>(), 2e-5);
    // Our own reader sees the same grids and the metadata the issue asks for.
    const auto meta = grid::read_vdb_metadata(grid);
    EXPECT_EQ(meta.integers.at("step"), 3);
    EXPECT_EQ(meta.strings.at("kernel"), "gaussian");
    EXPECT_DOUBLE_EQ(meta.numbers.at("width"), 0.005);
    EXPECT_DOUBLE_EQ(meta.numbers.at("cutoff"), 3.0);
    const auto velocity = grid::read_vdb_grid(grid, "velocity");
    EXPECT_EQ(velocity.components, 3);
    EXPECT_DOUBLE_EQ(velocity.voxel_size(), 0.004);
    EXPECT_GT(velocity.topology->active_voxel_count(), 10000U);
}

// A run LIGGGHTS simulated and VTK's vtkEnSightWriter exported (../shared/real-runs/chute):
// polydisperse, collisional, masses and spins of its own, shuffled. Every field the file
// holds is recomputed by numpy, and the integrals equal the particles' volume and mass.
TEST(GridCli, ARealLiggghtsRunAgreesWithNumpyAndConservesMass) {
    const std::filesystem::path chute = GRANARY_REAL_RUNS_DIR "/chute/chute.0.case";
    if (!std::filesystem::exists(chute) ||
        testing::run_command("/usr/bin/python3 -c 'import pyopenvdb, vtk, numpy' 2>/dev/null").rc !=
            0) {
        GRANARY_SKIP_UNLESS_REQUIRED("../shared/real-runs/chute or pyopenvdb/vtk/numpy is absent");
    }
    const auto store = testing::scratch_path("chute.store");
    ASSERT_EQ(granary(fmt::format("convert {} {} --quiet", chute.string(), store.string())).rc, 0);
    const auto grid = testing::scratch_path("chute.vdb");
    const auto particles = testing::scratch_path("chute.vtp");
    const auto run = granary(fmt::format(
        "grid {} --step 20 --fields solid_fraction,density,velocity,granular_temperature,"
        "angular_velocity,mean:type_n,kinetic_pressure -o {} --json",
        store.string(), grid.string()));
    ASSERT_EQ(run.rc, 0) << run.output;
    // The default width is half the median diameter: LIGGGHTS' radii 1.0–2.0 mm give 1.3 mm.
    EXPECT_NEAR(nlohmann::json::parse(run.output)["width"].get<double>(), 0.0013, 1e-4);
    ASSERT_EQ(granary(fmt::format("export {} --step 20 --surfaces off -o {} --quiet",
                                  store.string(), particles.string()))
                  .rc,
              0);
    const auto check = testing::run_command(fmt::format(
        "/usr/bin/python3 {}/tests/continuum/grid_vdb_check.py {} {} --mass mass_n --radius "
        "radius_n --velocity velocity_n 2>&1",
        GRANARY_SOURCE_DIR, grid.string(), particles.string()));
    ASSERT_EQ(check.rc, 0) << check.output;
    EXPECT_FALSE(grid::read_vdb_metadata(grid).numbers.contains("particle_density"))
        << "masses came from mass_n";
    // The run's own names size and colour its particles in a render of the grid's slice.
    const auto picture = granary(fmt::format(
        "render {} --step 20 --grid {} --slice velocity:0.1,0.02,0.04:0,1,0 --width 64 --height "
        "32 -o {} --json",
        store.string(), grid.string(), testing::scratch_path("chute.png").string()));
    ASSERT_EQ(picture.rc, 0) << picture.output;
    const auto rendered = nlohmann::json::parse(picture.output);
    EXPECT_EQ(rendered["color_by"], "velocity_n");
    EXPECT_EQ(rendered["frames"][0]["particles"], 6000);
    EXPECT_EQ(rendered["overlay"]["slices"], 1);
    const auto type = grid::read_vdb_grid(grid, "mean:type_n");
    for (const float t : type.values) {
        EXPECT_TRUE(t == 0.0f || (t >= 1.0f - 1e-5f && t <= 2.0f + 1e-5f)) << t;
    }
}

TEST(GridCli, SequencesNameAFilePerStepAndWindowsAverageAroundIt) {
    const auto out = testing::scratch_path("seq/g.vdb");
    std::filesystem::create_directories(out.parent_path());
    const auto run = granary(fmt::format(
        "grid {} --steps 1:5 --every 2 --time-window 3 --fields solid_fraction,kinetic_stress "
        "--voxel 0.005 -o {} --json",
        rotating_store().string(), out.string()));
    ASSERT_EQ(run.rc, 0) << run.output;
    const auto summary = nlohmann::json::parse(run.output);
    ASSERT_EQ(summary["files"].size(), 3U);
    const std::vector<std::pair<int, std::array<int, 2>>> expected{
        {1, {0, 2}}, {3, {2, 4}}, {5, {3, 5}}};
    for (std::size_t f = 0; f < 3; ++f) {
        const auto& file = summary["files"][f];
        EXPECT_EQ(file["step"], expected[f].first);
        EXPECT_EQ(file["time_window"][0], expected[f].second[0]);
        EXPECT_EQ(file["time_window"][1], expected[f].second[1]);
        const auto path = out.parent_path() / fmt::format("g_{:04d}.vdb", expected[f].first);
        EXPECT_EQ(file["file"], path.string());
        const auto names = grid::list_vdb(path);
        ASSERT_EQ(names.size(), 7U);  // solid_fraction and the six stress components
        EXPECT_EQ(grid::read_vdb_metadata(path).integers.at("time_window"), 3);
    }
    // Nothing but the three files: each was written under a temporary name and renamed.
    EXPECT_EQ(testing::folder_entries(out.parent_path()),
              (std::vector<std::string>{"g_0001.vdb", "g_0003.vdb", "g_0005.vdb"}));
}

// The spouted bed's gas field beside its particles, averaged over a window of three steps: the
// file's fluid_gas_velocity against the mean of the analytic field at those steps' times.
TEST(GridCli, FluidPartsAreResampledAndAveragedBesideTheParticles) {
    const auto run = testing::scratch_path("bed");
    const auto store = testing::scratch_path("bed.store");
    ASSERT_EQ(
        granary(fmt::format("generate spouted-bed {} --particles 3000 --steps 4", run.string())).rc,
        0);
    ASSERT_EQ(
        granary(fmt::format("convert {}/spouted-bed.case {} --quiet", run.string(), store.string()))
            .rc,
        0);
    const auto out = testing::scratch_path("bed.vdb");
    const auto r =
        granary(fmt::format("grid {} --step 2 --time-window 3 --voxel 0.002 --fluid "
                            "fluid -o {} --json",
                            store.string(), out.string()));
    ASSERT_EQ(r.rc, 0) << r.output;
    const auto summary = nlohmann::json::parse(r.output);
    const auto& file = summary["files"][0];
    EXPECT_EQ(file["grids"].back(), "fluid_gas_velocity");
    const auto gas = grid::read_vdb_grid(out, "fluid_gas_velocity");
    ASSERT_EQ(gas.components, 3);
    const generate::SpoutedBed bed({.particles = 3000, .seed = 1});
    const double dt = bed.default_dt();
    double sum2 = 0.0, peak = 0.0;
    std::size_t n = 0;
    const auto& t = *gas.topology;
    for (std::size_t leaf = 0; leaf < t.leaf_count(); ++leaf) {
        for (int o = 0; o < grid::kLeafVoxels; ++o) {
            if (!t.masks()[leaf].test(o))
                continue;
            const glm::dvec3 x{(t.origins()[leaf][0] + (o >> 6)) * 0.002,
                               (t.origins()[leaf][1] + ((o >> 3) & 7)) * 0.002,
                               (t.origins()[leaf][2] + (o & 7)) * 0.002};
            glm::dvec3 want{0.0};
            for (int s = 1; s <= 3; ++s)
                want += bed.gas_velocity(x, s * dt) / 3.0;
            const float* got = &gas.values[(leaf * grid::kLeafVoxels + o) * 3];
            const glm::dvec3 d = glm::dvec3(got[0], got[1], got[2]) - want;
            sum2 += d.x * d.x + d.y * d.y + d.z * d.z;
            peak = std::max(peak, std::hypot(want.x, want.y, want.z));
            ++n;
        }
    }
    ASSERT_GT(n, 10000U);
    EXPECT_LT(std::sqrt(sum2 / static_cast<double>(n)), 0.02 * peak)
        << "RMS resampling error of the averaged gas";
}

TEST(GridCli, BadRequestsFailWithAMessageAndWriteNothing) {
    const auto out = testing::scratch_path("bad/g.vdb");
    std::filesystem::create_directories(out.parent_path());
    const std::string store = rotating_store().string();
    const std::vector<std::pair<std::string, std::string>> cases{
        {fmt::format("grid {} --fields solid_fraction,speed -o {}", store, out.string()),
         "unknown field 'speed'"},
        {fmt::format("grid {} --fields mean:colour -o {}", store, out.string()),
         "no attribute 'colour'"},
        {fmt::format("grid {} --step 99 -o {}", store, out.string()), "out of range"},
        {fmt::format("grid {} -o {}.png", store, out.string()), "write a .vdb"},
        {fmt::format("grid {} --box 0,0,0,1,1 -o {}", store, out.string()), "six numbers"},
        {fmt::format("grid {} --voxel 0.00001 --width 0.01 -o {}", store, out.string()),
         "spans more than 30 voxels"},
        {fmt::format("grid {} --fluid nope -o {}", store, out.string()), "no part 'nope'"},
    };
    for (const auto& [args, message] : cases) {
        const auto r = granary(args);
        EXPECT_NE(r.rc, 0) << args;
        EXPECT_NE(r.output.find(message), std::string::npos) << args << "\n" << r.output;
    }
    EXPECT_TRUE(testing::folder_entries(out.parent_path()).empty());
}

}  // namespace
}  // namespace granary::continuum
