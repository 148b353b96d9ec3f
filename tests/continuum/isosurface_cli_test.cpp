// `granary isosurface` run as a user would, on a .vdb written with write_vdb: its summary, its
// .vtp read by VTK's own reader (from /usr/bin/python3), its .obj parsed back, and its errors.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "filters/continuum/isosurface.h"
#include "formats/vdb/vdb_file.h"
#include "tests/continuum/geometry_test_grids.h"
#include "tests/support/child_process.h"
#include "tests/support/scratch.h"
#include "tests/support/skip_policy.h"

namespace granary::continuum {
namespace {

const testing::BlurredBall kBall{{0.013, -0.027, 0.031}, 1.0, 0.15, 0.1};

testing::CommandRun granary(const std::string& args) {
    return testing::run_command(std::string(GRANARY_CLI) + " " + args + " 2>&1");
}

// A file holding the ball's solid fraction and a vector grid, as granary grid would write them.
std::filesystem::path ball_file() {
    auto path = testing::scratch_path("ball.vdb");
    grid::write_vdb(path, {kBall.grid(1, "solid_fraction"), kBall.grid(3, "velocity")}, {});
    return path;
}

struct ObjMesh {
    std::vector<std::array<float, 3>> vertices;
    std::vector<std::array<float, 3>> normals;
    std::vector<std::array<std::uint32_t, 3>> triangles;
};

// A reader of the subset of .obj the writer promises: v, vn and f v//vn lines, # comments.
ObjMesh read_obj(const std::filesystem::path& path) {
    ObjMesh m;
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream words(line);
        std::string tag;
        words >> tag;
        if (tag == "v" || tag == "vn") {
            std::array<float, 3> p{};
            words >> p[0] >> p[1] >> p[2];
            (tag == "v" ? m.vertices : m.normals).push_back(p);
        } else if (tag == "f") {
            std::array<std::uint32_t, 3> t{};
            for (auto& v : t) {
                std::string corner;
                words >> corner;
                const auto slashes = corner.find("//");
                EXPECT_NE(slashes, std::string::npos) << line;
                EXPECT_EQ(corner.substr(0, slashes), corner.substr(slashes + 2)) << line;
                v = static_cast<std::uint32_t>(std::stoul(corner.substr(0, slashes)) - 1);
            }
            m.triangles.push_back(t);
        } else {
            EXPECT_TRUE(tag.empty() || tag[0] == '#') << "unexpected line: " << line;
        }
        EXPECT_FALSE(words.fail()) << line;
    }
    return m;
}

TEST(IsosurfaceCli, VtpSummaryAndVtkAgreeWithTheSphere) {
    const auto vdb = ball_file();
    const auto vtp = testing::scratch_path("ball.vtp");
    const double level = kBall.fraction(kBall.radius);
    const auto r =
        granary(fmt::format("isosurface {} --field solid_fraction --value {} -o {} --json",
                            vdb.string(), level, vtp.string()));
    ASSERT_EQ(r.rc, 0) << r.output;
    const auto summary = nlohmann::json::parse(r.output);
    const auto in_process = isosurface(kBall.grid(1), float(level));
    EXPECT_EQ(summary["vertices"], in_process.vertices.size());
    EXPECT_EQ(summary["triangles"], in_process.triangles.size());
    EXPECT_TRUE(summary["closed"]);
    const double ball = 4.0 / 3.0 * std::numbers::pi;
    EXPECT_NEAR(summary["enclosed_volume"].get<double>() / ball, 1.0, 0.01);
    EXPECT_NEAR(summary["area"].get<double>() / (4 * std::numbers::pi), 1.0, 0.02);
    EXPECT_GE(summary["seconds"].get<double>(), summary["mesh_seconds"].get<double>());
    if (testing::run_command("/usr/bin/python3 -c 'import vtk, numpy' 2>/dev/null").rc != 0) {
        GRANARY_SKIP_UNLESS_REQUIRED("/usr/bin/python3 with vtk and numpy is absent");
    }
    const auto check = testing::run_command(fmt::format(
        "/usr/bin/python3 {}/tests/continuum/isosurface_vtk_check.py {} {} {} {} {} {} {} {} 2>&1",
        GRANARY_SOURCE_DIR, vtp.string(), kBall.centre[0], kBall.centre[1], kBall.centre[2],
        kBall.radius, 0.05 * kBall.voxel, in_process.vertices.size(), in_process.triangles.size()));
    EXPECT_EQ(check.rc, 0) << check.output;
}

TEST(IsosurfaceCli, ObjHoldsTheMeshExactly) {
    const auto vdb = ball_file();
    const auto obj = testing::scratch_path("ball.obj");
    // The vector grid's magnitude is the same ν; the default value is half its maximum.
    const auto r =
        granary(fmt::format("isosurface {} --field velocity --adaptivity 0.1 -o {} "
                            "--quiet",
                            vdb.string(), obj.string()));
    ASSERT_EQ(r.rc, 0) << r.output;
    EXPECT_TRUE(r.output.empty()) << r.output;
    const auto g = kBall.grid(3);
    float largest = 0.0f;
    for (std::size_t v = 0; v < g.values.size(); v += 3) {
        largest = std::max(largest, std::hypot(g.values[v], g.values[v + 1], g.values[v + 2]));
    }
    const auto truth = isosurface(g, 0.5f * largest, 0.1);
    const auto m = read_obj(obj);
    EXPECT_EQ(m.vertices, truth.vertices);
    EXPECT_EQ(m.normals, truth.normals);
    EXPECT_EQ(m.triangles, truth.triangles);
}

TEST(IsosurfaceCli, ClearErrors) {
    const auto vdb = ball_file();
    const auto unknown =
        granary(fmt::format("isosurface {} --field density --value 0.3 -o {}", vdb.string(),
                            testing::scratch_path("x.vtp").string()));
    EXPECT_NE(unknown.rc, 0);
    EXPECT_NE(unknown.output.find("density"), std::string::npos) << unknown.output;
    EXPECT_NE(unknown.output.find("solid_fraction (float)"), std::string::npos) << unknown.output;
    EXPECT_NE(unknown.output.find("velocity (vec3s)"), std::string::npos) << unknown.output;
    const auto extension = granary(
        fmt::format("isosurface {} -o {}", vdb.string(), testing::scratch_path("x.stl").string()));
    EXPECT_NE(extension.rc, 0);
    EXPECT_NE(extension.output.find(".vtp"), std::string::npos) << extension.output;
    EXPECT_FALSE(std::filesystem::exists(testing::scratch_path("x.stl")));
    const auto missing =
        granary(fmt::format("isosurface {} -o {}", testing::scratch_path("none.vdb").string(),
                            testing::scratch_path("x.vtp").string()));
    EXPECT_NE(missing.rc, 0);
    EXPECT_NE(missing.output.find("none.vdb"), std::string::npos) << missing.output;
    const auto help = granary("isosurface --help");
    EXPECT_EQ(help.rc, 0);
    EXPECT_NE(help.output.find("--adaptivity"), std::string::npos) << help.output;
}

}  // namespace
}  // namespace granary::continuum
