// `granary render` with continuum overlays, run as a user would: a small spouted-bed store, a
// .vdb written here with write_vdb from analytic fields (a linear field f = 10 z, a radial
// field whose 0.5 iso-surface is a sphere, a uniform upward velocity), streamlines of that
// velocity from `granary streamlines`, all drawn with --grid --slice --contours --isosurface
// --streamlines. The slice lies in front of the bed and is seen orthographically head-on, so
// each slice pixel's colour must be the colour map of the analytic value 10 z at that pixel;
// the contour tubes must lie on the rows where 10 z is a level; the iso-surface and the stream
// tubes must own pixels where they are. Both backends are held to the same truth.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "backends/shading.h"
#include "formats/image/exr_image.h"
#include "formats/vdb/vdb_file.h"
#include "tests/support/child_process.h"
#include "tests/support/scratch.h"
#include "tests/support/skip_policy.h"

namespace granary {
namespace {

namespace fs = std::filesystem;
using Point = std::array<double, 3>;

constexpr double kVoxel = 0.01;
constexpr double kSliceY = -0.03;  // in front of the bed (its particles lie in 0 <= y <= 0.015)
constexpr int kSize = 220;
constexpr double kViewHeight = 0.44;  // orthographic: 0.002 m a pixel
constexpr double kViewZ = 0.2;
const Point kBallCentre{0.06, -0.06, 0.3};
constexpr double kBallRadius = 0.05;  // the field 1 - |p - c| / R is 0.5 at R / 2

double linear_field(const Point& p) {
    return 10.0 * p[2];
}

// A grid of every voxel with centre in x ∈ [-0.1, 0.1], y ∈ [-0.1, 0.04], z ∈ [0, 0.4].
std::shared_ptr<const grid::LeafTopology> box_topology() {
    std::map<grid::Coord, grid::ActiveMask> leaves;
    for (int i = -10; i <= 10; ++i) {
        for (int j = -10; j <= 4; ++j) {
            for (int k = 0; k <= 40; ++k) {
                leaves[grid::leaf_origin(i, j, k)].set(grid::leaf_offset(i, j, k));
            }
        }
    }
    std::vector<grid::Coord> origins;
    std::vector<grid::ActiveMask> masks;
    for (const auto& [origin, mask] : leaves) {
        origins.push_back(origin);
        masks.push_back(mask);
    }
    return std::make_shared<grid::LeafTopology>(kVoxel, origins, masks);
}

template <typename F>
grid::VoxelGrid fill(const std::string& name, int components,
                     const std::shared_ptr<const grid::LeafTopology>& topology, F value) {
    grid::VoxelGrid g;
    g.name = name;
    g.components = components;
    g.topology = topology;
    g.values.assign(topology->leaf_count() * grid::kLeafVoxels * components, 0.0f);
    for (std::size_t n = 0; n < topology->leaf_count(); ++n) {
        const auto& o = topology->origins()[n];
        for (int v = 0; v < grid::kLeafVoxels; ++v) {
            const grid::Coord c{o[0] + (v >> 6), o[1] + ((v >> 3) & 7), o[2] + (v & 7)};
            const Point p{c[0] * kVoxel, c[1] * kVoxel, c[2] * kVoxel};
            const std::array<float, 3> x = value(p);
            for (int k = 0; k < components; ++k) {
                g.values[(n * grid::kLeafVoxels + v) * components + k] = x[k];
            }
        }
    }
    return g;
}

struct Fixture {
    fs::path dir, store, vdb, vtp, camera;
};

std::string cli() {
    return GRANARY_CLI;
}

void must_run(const std::string& command) {
    const auto run = testing::run_command(command + " 2>&1");
    ASSERT_EQ(run.rc, 0) << command << "\n" << run.output;
}

const Fixture& fixture() {
    static const Fixture f = [] {
        Fixture x;
        x.dir = testing::scratch_path("render-overlay");
        const auto& dir = x.dir;
        fs::create_directories(dir);
        x.store = dir / "bed.granary";
        x.vdb = dir / "fields.vdb";
        x.vtp = dir / "stream.vtp";
        x.camera = dir / "front.json";
        must_run(
            fmt::format("{} generate spouted-bed {} --particles 1500 --steps 2 --force --quiet",
                        cli(), (dir / "bed").string()));
        must_run(fmt::format("{} convert {} {} --quiet", cli(),
                             (dir / "bed" / "spouted-bed.case").string(), x.store.string()));
        const auto topology = box_topology();
        const auto linear = fill("linear", 1, topology, [](const Point& p) {
            return std::array<float, 3>{static_cast<float>(linear_field(p)), 0, 0};
        });
        const auto ball = fill("ball", 1, topology, [](const Point& p) {
            const double d =
                std::hypot(p[0] - kBallCentre[0], p[1] - kBallCentre[1], p[2] - kBallCentre[2]);
            return std::array<float, 3>{static_cast<float>(1.0 - d / kBallRadius), 0, 0};
        });
        const auto velocity = fill("velocity", 3, topology, [](const Point&) {
            return std::array<float, 3>{0.0f, 0.0f, 1.0f};
        });
        grid::write_vdb(x.vdb, {linear, ball, velocity}, {});
        must_run(
            fmt::format("{} streamlines {} --seeds line:-0.08,-0.045,0.05:-0.06,-0.045,0.05:3 "
                        "--direction forward -o {} --quiet",
                        cli(), x.vdb.string(), x.vtp.string()));
        std::ofstream(x.camera) << nlohmann::json{
            {"format", "granary-camera"},    {"format_version", 1},
            {"projection", "orthographic"},  {"eye", {0.0, -1.0, kViewZ}},
            {"look_at", {0.0, 0.0, kViewZ}}, {"up", {0.0, 0.0, 1.0}},
            {"ortho_height", kViewHeight}};
        return x;
    }();
    return f;
}

// The framebuffer of the overlay render by `backend`; its --json summary into `summary`.
render::Framebuffer render_overlay(const std::string& backend, nlohmann::json& summary) {
    const auto& f = fixture();
    const auto out = f.dir / ("overlay-" + backend + ".exr");
    const auto command = fmt::format(
        "{} render {} --backend {} --surfaces off --camera {} --width {} --height {} "
        "--grid {} --slice linear:0,{},0.2:0,1,0 --slice-range 0:4 --contours linear:1,2,3 "
        "--isosurface ball:0.5 --streamlines {} -o {} --json 2>&1",
        cli(), f.store.string(), backend, f.camera.string(), kSize, kSize, f.vdb.string(), kSliceY,
        f.vtp.string(), out.string());
    const auto run = testing::run_command(command);
    EXPECT_EQ(run.rc, 0) << command << "\n" << run.output;
    if (run.rc != 0) {
        return {};
    }
    summary = nlohmann::json::parse(run.output);
    return image::read_exr(out.string());
}

// The world point of pixel (x, y) on the slice plane, as scene/README.md's orthographic rays.
Point slice_point(int x, int y) {
    const double half = kViewHeight / 2;
    return {(2.0 * (x + 0.5) / kSize - 1.0) * half, kSliceY,
            kViewZ + (1.0 - 2.0 * (y + 0.5) / kSize) * half};
}

// Scene objects: 1 particle batch, meshes (slice, iso-surface), tubes (contours, streamlines).
constexpr std::uint32_t kSliceObject = 2;
constexpr std::uint32_t kSurfaceObject = 3;
constexpr std::uint32_t kContourObject = 4;
constexpr std::uint32_t kStreamObject = 5;

void check_overlay(const std::string& backend) {
    nlohmann::json summary;
    const render::Framebuffer fb = render_overlay(backend, summary);
    ASSERT_EQ(fb.width, kSize);
    EXPECT_EQ(summary["overlay"]["slices"], 1);
    EXPECT_EQ(summary["overlay"]["streamlines"], 3);
    EXPECT_GT(summary["overlay"]["isosurface_triangles"].get<int>(), 200);
    render::Camera camera;
    camera.projection = render::Projection::orthographic;
    camera.eye = {0.0f, -1.0f, static_cast<float>(kViewZ)};
    camera.look_at = {0.0f, 0.0f, static_cast<float>(kViewZ)};
    camera.ortho_height = static_cast<float>(kViewHeight);
    const auto frame = render::camera_frame(camera, kSize, kSize);
    const render::Lights lights;
    const auto dirs = render::shading::light_directions(lights, frame);
    const auto& map = render::ColorMap::named("coolwarm");
    int slice_pixels = 0;
    std::set<std::uint32_t> objects;
    for (int y = 0; y < kSize; ++y) {
        for (int x = 0; x < kSize; ++x) {
            const auto i = fb.index(x, y);
            objects.insert(fb.object[i]);
            const Point p = slice_point(x, y);
            if (fb.object[i] == kContourObject) {
                // On a contour line: within a tube radius (a quarter voxel) of a level's row.
                const double v = linear_field(p);
                EXPECT_LT(std::abs(v - std::round(v)), 10.0 * (kVoxel / 4 + 0.0015))
                    << "contour pixel " << x << "," << y << " at 10 z = " << v;
            }
            if (fb.object[i] != kSliceObject) {
                continue;
            }
            const float t = render::shading::ramp(static_cast<float>(linear_field(p)), 0, 4);
            const glm::vec3 want = render::shading::shade(map.sample_linear(t), -frame.forward,
                                                          -frame.forward, dirs, lights);
            for (int c = 0; c < 3; ++c) {
                ASSERT_NEAR(fb.rgba[4 * i + c], want[c], 2e-3)
                    << "slice pixel " << x << "," << y << " channel " << c
                    << " at 10 z = " << linear_field(p);
            }
            ++slice_pixels;
        }
    }
    EXPECT_GT(slice_pixels, kSize * kSize / 3);
    for (const auto o : {kSliceObject, kSurfaceObject, kContourObject, kStreamObject}) {
        EXPECT_TRUE(objects.count(o) == 1) << "no pixel shows object " << o;
    }
    // The sphere's centre pixel is the iso-surface's.
    const int cx = static_cast<int>((kBallCentre[0] / (kViewHeight / 2) + 1) / 2 * kSize);
    const int cy =
        static_cast<int>((1 - (kBallCentre[2] - kViewZ) / (kViewHeight / 2)) / 2 * kSize);
    EXPECT_EQ(fb.object[fb.index(cx, cy)], kSurfaceObject);
}

TEST(RenderOverlayCli, EmbreeSliceIsTheColourMapOfTheAnalyticField) {
    check_overlay("embree");
}

TEST(RenderOverlayCli, OpenGLSliceIsTheColourMapOfTheAnalyticField) {
    const auto probe = testing::run_command(
        fmt::format("{} render {} --backend opengl --width 8 --height 8 -o {} --quiet 2>&1", cli(),
                    fixture().store.string(), (fixture().dir / "probe.png").string()));
    if (probe.rc != 0) {
        GRANARY_SKIP_UNLESS_REQUIRED("the opengl backend cannot render here: " + probe.output);
    }
    check_overlay("opengl");
}

TEST(RenderOverlayCli, MistakesAreNamed) {
    const auto& f = fixture();
    const auto run = [&](const std::string& args) {
        return testing::run_command(fmt::format("{} render {} -o {} {} 2>&1", cli(),
                                                f.store.string(), (f.dir / "x.png").string(),
                                                args));
    };
    const auto no_grid = run("--slice linear:0,0,0:0,1,0");
    EXPECT_NE(no_grid.rc, 0);
    EXPECT_NE(no_grid.output.find("needs --grid"), std::string::npos) << no_grid.output;
    const auto bad = run(fmt::format("--grid {} --slice linear:0,0:0,1,0", f.vdb.string()));
    EXPECT_NE(bad.rc, 0);
    EXPECT_NE(bad.output.find("is not three numbers"), std::string::npos) << bad.output;
    const auto missing = run(fmt::format("--grid {} --isosurface nope:1", f.vdb.string()));
    EXPECT_NE(missing.rc, 0);
    EXPECT_NE(missing.output.find("nope"), std::string::npos) << missing.output;
    const auto lone = run(fmt::format("--grid {} --contours linear:1", f.vdb.string()));
    EXPECT_NE(lone.rc, 0);
    EXPECT_NE(lone.output.find("give at least one --slice"), std::string::npos) << lone.output;
}

}  // namespace
}  // namespace granary
