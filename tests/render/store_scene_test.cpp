// Scenes built from a store's step carry the step's particles exactly (centre, radius, ID), the
// colouring scalar (a vector's length) and range, and the step's surfaces; pathlines written by
// `granary pathlines` come back through VTK's reader as the same polylines.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "converters/ensight_to_store.h"
#include "core/error.h"
#include "filters/pathlines/pathlines.h"
#include "filters/pathlines/vtp_sink.h"
#include "filters/render/store_scene.h"
#include "filters/surfaces/triangulate.h"
#include "formats/vtk_xml/vtp_polyline_reader.h"
#include "tests/support/scratch.h"
#include "tools/generate/dem_case.h"
#include "tools/generate/run_writer.h"

namespace granary {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path& blender_store() {
    static const fs::path store = [] {
        const auto dir = testing::scratch_path("scene-run");
        fs::remove_all(dir);
        fs::create_directories(dir);
        const auto c = generate::make_case("ribbon-blender", {3000, 7});
        generate::RunOptions o;
        o.steps = 4;
        o.progress = false;
        const auto s = generate::write_run(*c, dir, o);
        const auto path = testing::scratch_path("scene.granary");
        fs::remove_all(path);
        convert::ConvertOptions co;
        co.progress = false;
        (void)convert::convert_ensight(dir / s.case_file, path, co);
        return path;
    }();
    return store;
}

TEST(StoreScene, ParticlesAndSurfacesAreTheStepsOwn) {
    const auto store = store::Store::open(blender_store());
    filters::StoreSceneRequest q;
    q.step = 2;
    q.color_by = "velocity";
    const auto scene = filters::scene_from_store(store, q);
    const auto p = store.read_step(2);
    ASSERT_EQ(scene.particles.size(), 1u);
    const auto& batch = scene.particles[0];
    ASSERT_EQ(batch.size(), p.count());
    const auto names = store.attribute_names({});
    const auto radius =
        static_cast<std::size_t>(std::find(names.begin(), names.end(), "radius") - names.begin());
    const auto velocity =
        static_cast<std::size_t>(std::find(names.begin(), names.end(), "velocity") - names.begin());
    float lo = INFINITY;
    float hi = -INFINITY;
    for (std::size_t i = 0; i < p.count(); ++i) {
        EXPECT_EQ(batch.ids[i], p.ids[i]);
        EXPECT_EQ(batch.spheres[i].x, p.position[3 * i]) << "particle " << i;
        EXPECT_EQ(batch.spheres[i].y, p.position[3 * i + 1]) << "particle " << i;
        EXPECT_EQ(batch.spheres[i].z, p.position[3 * i + 2]) << "particle " << i;
        EXPECT_EQ(batch.spheres[i].w, p.attributes[radius][i]);
        const auto* v = &p.attributes[velocity][3 * i];
        const float speed = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        EXPECT_NEAR(batch.coloring.scalar[i], speed, 1e-6f * (1.0f + speed));
        lo = std::min(lo, speed);
        hi = std::max(hi, speed);
    }
    EXPECT_NEAR(batch.coloring.mapping.lo, lo, 1e-6f);
    EXPECT_NEAR(batch.coloring.mapping.hi, hi, 1e-6f);
    // Every part with a surface, triangulated as export does it.
    const auto parts = store.read_parts(2);
    std::size_t with_surface = 0;
    for (const auto& part : parts) {
        const auto t = filters::triangulate(part);
        if (t.triangles.empty()) {
            continue;
        }
        ASSERT_LT(with_surface, scene.meshes.size());
        EXPECT_EQ(scene.meshes[with_surface].triangles.size() * 3, t.triangles.size());
        EXPECT_EQ(scene.meshes[with_surface].vertices.size() * 3, part.xyz.size());
        ++with_surface;
    }
    EXPECT_EQ(scene.meshes.size(), with_surface);
    EXPECT_GT(with_surface, 0u);
    EXPECT_NO_THROW(scene.validate());

    q.surfaces = false;
    q.color_range = std::pair{0.0f, 2.0f};
    q.opacity_by = "radius";
    const auto bare = filters::scene_from_store(store, q);
    EXPECT_TRUE(bare.meshes.empty());
    EXPECT_EQ(bare.particles[0].coloring.mapping.hi, 2.0f);
    EXPECT_EQ(bare.particles[0].opacity.scalar.size(), p.count());
}

TEST(StoreScene, UnknownAttributesAreNamedWithTheValidOnes) {
    const auto store = store::Store::open(blender_store());
    filters::StoreSceneRequest q;
    q.color_by = "speed";
    try {
        (void)filters::scene_from_store(store, q);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_THAT(e.full_message(), HasSubstr("no particle attribute 'speed'"));
        EXPECT_THAT(e.full_message(), HasSubstr("velocity"));
    }
    q.color_by.clear();
    q.radius_by = "size";
    EXPECT_THROW((void)filters::scene_from_store(store, q), ValueError);
    q.radius = 0.01f;  // a given radius when the store has no such attribute
    const auto scene = filters::scene_from_store(store, q);
    EXPECT_EQ(scene.particles[0].spheres[0].w, 0.01f);
}

TEST(VtpPolylines, PathlinesWrittenByTheSinkReadBackAsTheSameLines) {
    const auto store = store::Store::open(blender_store());
    filters::PathlineRequest r;
    r.ids = {1, 17, 2000};
    const auto path = testing::scratch_path("scene-paths.vtp");
    filters::VtpPathlineSink sink(path);
    (void)filters::extract_pathlines(store, r, sink);
    const auto t = store.read_trajectories(r.ids, 0, store.step_count() - 1, {"velocity"});
    const auto lines = vtk_xml::read_vtp_polylines(path, "velocity");
    ASSERT_EQ(lines.line_count(), 3u);
    for (std::size_t l = 0; l < 3; ++l) {
        ASSERT_EQ(lines.line_starts[l + 1] - lines.line_starts[l], store.step_count());
        for (std::size_t s = 0; s < store.step_count(); ++s) {
            const std::size_t at = lines.line_starts[l] + s;
            for (int a = 0; a < 3; ++a) {
                EXPECT_EQ(lines.xyz[3 * at + a], t.position[3 * t.at(l, s) + a]);
            }
            const auto* v = &t.attributes[0][3 * t.at(l, s)];
            EXPECT_NEAR(lines.values[at], std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), 1e-6);
        }
    }
    EXPECT_THROW((void)vtk_xml::read_vtp_polylines(path, "temperature"), ValueError);
    EXPECT_THROW((void)vtk_xml::read_vtp_polylines(testing::scratch_path("absent.vtp")), IoError);
}

}  // namespace
}  // namespace granary
