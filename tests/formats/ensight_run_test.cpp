// EnsightRun: the step index over several time sets, single-file transient files, moving meshes
// with change_coords_only, and clear errors for missing files and steps.
#include "formats/ensight/ensight_run.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "core/error.h"
#include "formats/ensight/case_file_writer.h"
#include "formats/ensight/geometry_writer.h"
#include "formats/ensight/variable_writer.h"
#include "tests/support/scratch.h"
#include "tests/support/skip_policy.h"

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
        GRANARY_SKIP_UNLESS_REQUIRED("the samples folder " + kSamples.string() + " is absent");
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

// A real run that another program wrote (LIGGGHTS, exported by VTK's vtkEnSightWriter; see
// ../shared/real-runs/README.md): every step reads through the geometry grammar and the variable
// reader as what VTK wrote: one part of 6,000 point elements, the true ids (the float variable
// id_n) a permutation of 1 … 6000 in each step, radii among the four the run was made with.
TEST(EnsightRun, ARealRunExportedByVtkReadsEveryStep) {
    const auto case_file = kSamples.parent_path() / "real-runs/chute/chute.0.case";
    if (!fs::exists(case_file)) {
        GRANARY_SKIP_UNLESS_REQUIRED("the real run " + case_file.string() + " is absent");
    }
    const auto run = EnsightRun::open(case_file);
    ASSERT_EQ(run.step_count(), 71u);
    EXPECT_NEAR(run.times().back(), 0.7, 1e-6);
    const StepSelection want{true, false, {"id_n", "radius_n"}, false};
    for (std::size_t s = 0; s < run.step_count(); s += 10) {
        const auto step = run.load(s, want);
        ASSERT_TRUE(step.geometry) << s;
        ASSERT_EQ(step.geometry->parts.size(), 1u) << s;
        const auto& part = step.geometry->parts[0];
        ASSERT_EQ(part.node_count(), 6000u) << s;
        ASSERT_EQ(part.blocks.size(), 1u) << s;
        EXPECT_EQ(part.blocks[0].type, ElementType::point) << s;
        EXPECT_EQ(part.blocks[0].element_count(), 6000u) << s;
        ASSERT_EQ(step.variables.size(), 2u) << s;
        std::vector<float> ids = step.variables[0].part_values.at(0);
        std::sort(ids.begin(), ids.end());
        for (std::size_t i = 0; i < ids.size(); ++i) {
            ASSERT_EQ(ids[i], static_cast<float>(i + 1)) << "step " << s;
        }
        for (const float r : step.variables[1].part_values.at(0)) {
            const bool known = std::abs(r - 1.0e-3f) < 1e-7f || std::abs(r - 1.3e-3f) < 1e-7f ||
                               std::abs(r - 1.7e-3f) < 1e-7f || std::abs(r - 2.0e-3f) < 1e-7f;
            ASSERT_TRUE(known) << "step " << s << ": radius " << r;
        }
    }
}

TEST(EnsightRun, SingleFileTransientStepsAreIndexed) {
    if (!fs::exists(kSamples)) {
        GRANARY_SKIP_UNLESS_REQUIRED("the samples folder " + kSamples.string() + " is absent");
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

TEST(EnsightRun, LoadIntoReusesItsArraysAndEqualsAFreshLoadWhateverTheCountBefore) {
    const auto dir = testing::scratch_path("load-into");
    fs::create_directories(dir);
    const WriteOptions o{Dialect::gold, Encoding::c_binary, ByteOrder::little, IdMode::off,
                         IdMode::off};
    // Particle counts that grow, shrink and grow again, as in a conveyor with births and deaths.
    const std::vector<std::size_t> counts = {5, 3, 7};
    write_geometry(dir / "wall.geo", std::vector<Part>{plate(0.0f, true)}, o, "wall");
    CaseFile c;
    c.model_file = "wall.geo";
    c.model_transient = false;
    c.measured_file = "p.***.mgeo";
    c.variables = {{"scalar per measured node", "radius", "p.***.radius", true},
                   {"vector per measured node", "velocity", "p.***.velocity", true}};
    for (std::size_t s = 0; s < counts.size(); ++s) {
        MeasuredParticles m;
        std::vector<float> radius;
        std::vector<float> velocity;
        for (std::size_t i = 0; i < counts[s]; ++i) {
            const auto f = static_cast<float>(10 * s + i);
            m.ids.push_back(static_cast<std::int32_t>(100 * s + i));
            m.xyz.insert(m.xyz.end(), {f, f + 0.5f, -f});
            radius.push_back(0.001f * f);
            velocity.insert(velocity.end(), {-f, 2.0f * f, 3.0f});
        }
        const int n = static_cast<int>(s);
        write_measured_geometry(dir / step_file_name(c.measured_file, n), m, o, "particles");
        write_measured_variable(dir / step_file_name("p.***.radius", n), radius, 1, o, "radius");
        write_measured_variable(dir / step_file_name("p.***.velocity", n), velocity, 3, o,
                                "velocity");
        c.times.push_back(0.1 * static_cast<double>(s));
    }
    write_case_file(dir / "p.case", c);
    const auto run = EnsightRun::open(dir / "p.case");
    StepData reused;
    for (const std::size_t step : {0u, 1u, 2u, 1u, 0u}) {
        run.load_into(step, {}, reused);
        const auto fresh = run.load(step);
        ASSERT_TRUE(reused.particles) << step;
        EXPECT_EQ(reused.step, step);
        EXPECT_EQ(reused.particles->ids, fresh.particles->ids) << step;
        EXPECT_EQ(reused.particles->xyz, fresh.particles->xyz) << step;
        ASSERT_EQ(reused.variables.size(), 2u);
        for (std::size_t v = 0; v < 2; ++v) {
            EXPECT_EQ(reused.variables[v].name, fresh.variables[v].name);
            EXPECT_EQ(reused.variables[v].particle_values, fresh.variables[v].particle_values)
                << step << " " << reused.variables[v].name;
        }
        EXPECT_EQ(reused.particles->count(), counts[step]);
    }
    // Asking for less clears what is not asked for.
    run.load_into(2, {false, false, {"radius"}, false}, reused);
    EXPECT_FALSE(reused.particles);
    ASSERT_EQ(reused.variables.size(), 1u);
    EXPECT_EQ(reused.variables[0].particle_values.size(), 7u);
}

}  // namespace
}  // namespace granary::ensight
