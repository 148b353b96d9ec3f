// The camera convention (frame, primary rays, fitting) and camera files.
#include "scene/camera.h"

#include "core/error.h"
#include "tests/support/scratch.h"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace granary::render {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

void expect_near(const glm::vec3& a, const glm::vec3& b, float tol = 1e-6f) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

Camera looking_down_y() {
    Camera c;
    c.eye = {0, -5, 0};
    c.look_at = {0, 0, 0};
    c.up = {0, 0, 2};  // any length
    c.fov_y_degrees = 90.0f;
    return c;
}

TEST(CameraFrame, ForwardRightUpFollowTheConvention) {
    const CameraFrame f = camera_frame(looking_down_y(), 200, 100);
    expect_near(f.forward, {0, 1, 0});
    expect_near(f.right, {1, 0, 0});  // cross(forward, up)
    expect_near(f.up, {0, 0, 1});
    EXPECT_NEAR(f.half_height, 1.0f, 1e-6f);  // tan(45°)
    EXPECT_NEAR(f.half_width, 2.0f, 1e-6f);   // × 200/100
    Camera o = looking_down_y();
    o.projection = Projection::orthographic;
    o.ortho_height = 3.0f;
    const CameraFrame g = camera_frame(o, 200, 100);
    EXPECT_FLOAT_EQ(g.half_height, 1.5f);
    EXPECT_FLOAT_EQ(g.half_width, 3.0f);
}

TEST(CameraFrame, UpNeedNotBePerpendicular) {
    Camera c = looking_down_y();
    c.up = {0, 1, 1};
    const CameraFrame f = camera_frame(c, 10, 10);
    expect_near(f.up, {0, 0, 1});
    EXPECT_NEAR(glm::dot(f.up, f.forward), 0.0f, 1e-6f);
}

TEST(CameraFrame, DegenerateCamerasAreRefused) {
    Camera c = looking_down_y();
    c.look_at = c.eye;
    EXPECT_THROW(camera_frame(c, 10, 10), ValueError);
    c = looking_down_y();
    c.up = {0, 3, 0};
    EXPECT_THROW(camera_frame(c, 10, 10), ValueError);
    c = looking_down_y();
    c.fov_y_degrees = 180.0f;
    EXPECT_THROW(camera_frame(c, 10, 10), ValueError);
    c.fov_y_degrees = 0.0f;
    EXPECT_THROW(camera_frame(c, 10, 10), ValueError);
    c = looking_down_y();
    EXPECT_THROW(camera_frame(c, 0, 10), ValueError);
    c.projection = Projection::orthographic;
    c.ortho_height = -1.0f;
    EXPECT_THROW(camera_frame(c, 10, 10), ValueError);
}

TEST(PrimaryRay, PerspectiveCornersAndCentre) {
    const Camera c = looking_down_y();
    const CameraFrame f = camera_frame(c, 200, 100);
    const Ray centre = primary_ray(f, 200, 100, 100.0f, 50.0f);
    expect_near(centre.origin, c.eye);
    expect_near(centre.direction, {0, 1, 0});
    // Top-left corner: ndc (-1, +1) → forward - 2 right + 1 up.
    const Ray tl = primary_ray(f, 200, 100, 0.0f, 0.0f);
    expect_near(tl.direction, glm::normalize(glm::vec3(-2, 1, 1)));
    // Bottom-right corner: ndc (+1, -1).
    const Ray br = primary_ray(f, 200, 100, 200.0f, 100.0f);
    expect_near(br.direction, glm::normalize(glm::vec3(2, 1, -1)));
    EXPECT_NEAR(glm::length(br.direction), 1.0f, 1e-6f);
}

TEST(PrimaryRay, OrthographicRaysAreParallel) {
    Camera c = looking_down_y();
    c.projection = Projection::orthographic;
    c.ortho_height = 4.0f;
    const CameraFrame f = camera_frame(c, 100, 100);
    const Ray tl = primary_ray(f, 100, 100, 0.0f, 0.0f);
    expect_near(tl.origin, {-2, -5, 2});
    expect_near(tl.direction, {0, 1, 0});
    const Ray p = primary_ray(f, 100, 100, 75.0f, 50.0f);
    expect_near(p.origin, {1, -5, 0});
    expect_near(p.direction, {0, 1, 0});
}

TEST(FitCamera, BoundingSphereJustFitsTheView) {
    Bounds b;
    b.extend(glm::vec3(1, 1, 1));
    b.extend(glm::vec3(3, 5, 5));
    const float radius = 0.5f * b.diagonal();
    Camera c = looking_down_y();
    c.fov_y_degrees = 40.0f;
    // Wide image: the vertical field of view is the smaller one.
    Camera wide = fit_camera(c, b, 300, 100);
    expect_near(wide.look_at, {2, 3, 3});
    expect_near(glm::normalize(wide.look_at - wide.eye), {0, 1, 0});
    EXPECT_NEAR(glm::length(wide.look_at - wide.eye), radius / std::sin(glm::radians(20.0f)),
                1e-4f);
    // Tall image: the horizontal one.
    Camera tall = fit_camera(c, b, 100, 300);
    const float half_x = std::atan(std::tan(glm::radians(20.0f)) / 3.0f);
    EXPECT_NEAR(glm::length(tall.look_at - tall.eye), radius / std::sin(half_x), 1e-3f);
    // Orthographic: the height covers the sphere in the narrower direction.
    c.projection = Projection::orthographic;
    EXPECT_NEAR(fit_camera(c, b, 300, 100).ortho_height, 2 * radius, 1e-5f);
    EXPECT_NEAR(fit_camera(c, b, 100, 300).ortho_height, 6 * radius, 1e-4f);
    EXPECT_GT(glm::length(fit_camera(c, b, 100, 300).eye - glm::vec3(2, 3, 3)), radius);
    // Unchanged without auto_fit or bounds.
    c.auto_fit = false;
    expect_near(fit_camera(c, b, 100, 100).eye, c.eye);
    c.auto_fit = true;
    expect_near(fit_camera(c, Bounds{}, 100, 100).eye, c.eye);
}

// ---- Camera files ----

std::string write_text(const std::string& name, const std::string& text) {
    const auto path = testing::scratch_path(name).string();
    std::ofstream(path) << text;
    return path;
}

TEST(CameraFile, RoundTripsEveryMember) {
    Camera c;
    c.projection = Projection::orthographic;
    c.eye = {0.1f, -2.5f, 1e-7f};
    c.look_at = {3, 4, 5};
    c.up = {0, 0.3f, 1};
    c.fov_y_degrees = 33.3f;
    c.ortho_height = 0.7f;
    c.auto_fit = true;
    const auto path = testing::scratch_path("cam.json").string();
    write_camera_file(path, c);
    const Camera r = read_camera_file(path);
    EXPECT_EQ(r.projection, c.projection);
    EXPECT_EQ(r.eye, c.eye);
    EXPECT_EQ(r.look_at, c.look_at);
    EXPECT_EQ(r.up, c.up);
    EXPECT_EQ(r.fov_y_degrees, c.fov_y_degrees);
    EXPECT_EQ(r.ortho_height, c.ortho_height);
    EXPECT_EQ(r.auto_fit, c.auto_fit);
    // Shortest decimals, and no temporary left beside the file.
    std::ifstream in(path);
    const std::string text((std::istreambuf_iterator<char>(in)), {});
    EXPECT_THAT(text, HasSubstr("0.1,"));
    EXPECT_THAT(text, HasSubstr("\"granary-camera\""));
    int files = 0;
    for ([[maybe_unused]] const auto& e :
         std::filesystem::directory_iterator(std::filesystem::path(path).parent_path())) {
        ++files;
    }
    EXPECT_EQ(files, 1);
}

TEST(CameraFile, MinimalFileTakesDefaults) {
    const auto path = write_text("min.json", R"({"eye": [0, -3, 0], "look_at": [0, 0, 0]})");
    const Camera c = read_camera_file(path);
    EXPECT_EQ(c.projection, Projection::perspective);
    EXPECT_EQ(c.up, glm::vec3(0, 0, 1));
    EXPECT_EQ(c.fov_y_degrees, 30.0f);
    EXPECT_FALSE(c.auto_fit);  // a file that names an eye means that eye
}

struct BadFile {
    const char* text;
    const char* message;
    bool value_error;  // else FormatError
    bool schema_rejects;
};

const std::vector<BadFile>& bad_files() {
    static const std::vector<BadFile> cases{
        {R"({"eye": [0, 1], "look_at": [0, 0, 0]})", "/eye: expected an array of 3 numbers", false,
         true},
        {R"({"eye": [0, 1, "x"], "look_at": [0, 0, 0]})", "/eye: expected an array of 3 numbers",
         false, true},
        {R"({"eye": [0, 1, 2]})", "/look_at: missing", false, true},
        {R"({"eye": [0, 1, 2], "look_at": [0, 0, 0], "projection": "fisheye"})",
         "/projection: expected \"perspective\" or \"orthographic\"", false, true},
        {R"({"eye": [0, 1, 2], "look_at": [0, 0, 0], "fov": 3})", "/fov: unknown member", false,
         true},
        {R"({"eye": [0, 1, 2], "look_at": [0, 0, 0], "auto_fit": 1})",
         "/auto_fit: expected true or false", false, true},
        {R"({"eye": [0, 1, 2], "look_at": [0, 0, 0], "fov_y_degrees": 200})",
         "/fov_y_degrees: 200 is outside (0, 180)", true, true},
        {R"({"eye": [0, 1, 2], "look_at": [0, 0, 0], "ortho_height": 0})",
         "/ortho_height: 0 must be positive", true, true},
        {R"({"eye": [0, 1, 1e300], "look_at": [0, 0, 0]})", "/eye/2: does not fit a 32-bit float",
         true, false},
        {R"({"eye": [0, 1, 2], "look_at": [0, 1, 2]})", "/look_at: equals /eye", true, false},
        {R"({"eye": [0, 1, 2], "look_at": [0, 0, 0], "up": [0, 2, 4]})", "/up: is zero or parallel",
         true, false},
        {R"({"eye": [0, 1, 2], "look_at": [0, 0, 0], "format_version": 2})",
         "/format_version: version 2 is not supported", false, true},
        {R"([1, 2, 3])", "expected a JSON object", false, true},
    };
    return cases;
}

TEST(CameraFile, BadFilesNameTheFileAndJsonPath) {
    int n = 0;
    for (const BadFile& bad : bad_files()) {
        const auto path = write_text(fmt::format("bad{}.json", n++), bad.text);
        try {
            (void)read_camera_file(path);
            ADD_FAILURE() << "accepted " << bad.text;
        } catch (const ValueError& e) {
            EXPECT_TRUE(bad.value_error) << bad.text;
            EXPECT_THAT(e.what(), AllOf(HasSubstr(path + ": "), HasSubstr(bad.message)));
        } catch (const FormatError& e) {
            EXPECT_FALSE(bad.value_error) << bad.text;
            EXPECT_THAT(e.what(), AllOf(HasSubstr(path + ": "), HasSubstr(bad.message)));
        }
    }
}

TEST(CameraFile, SyntaxErrorsNameTheByte) {
    const auto path = write_text("syntax.json", R"({"eye": [0, 1, 2],, "look_at": [0, 0, 0]})");
    try {
        (void)read_camera_file(path);
        FAIL() << "accepted";
    } catch (const FormatError& e) {
        EXPECT_THAT(e.what(), AllOf(HasSubstr(path + ", byte 18: "), HasSubstr("not valid JSON")));
    }
    EXPECT_THROW(read_camera_file(testing::scratch_path("missing.json").string()), IoError);
}

// The schema and the reader agree: what we write validates, what the reader refuses for its
// shape the schema refuses too.
TEST(CameraFile, WrittenFileMatchesTheSchema) {
    if (!std::filesystem::exists("/usr/bin/python3")) {
        GTEST_SKIP() << "no /usr/bin/python3";
    }
    const std::string check =
        "/usr/bin/python3 -c \"import json, jsonschema, os, sys\n"
        "s = json.load(open(sys.argv[1]))\n"
        "jsonschema.Draft202012Validator.check_schema(s)\n"
        "v = jsonschema.Draft202012Validator(s)\n"
        "bad = [f for f in sys.argv[2:] if os.path.basename(f).startswith('bad')]\n"
        "good = [f for f in sys.argv[2:] if f not in bad]\n"
        "errs = [f for f in good if not v.is_valid(json.load(open(f)))]\n"
        "errs += [f for f in bad if v.is_valid(json.load(open(f)))]\n"
        "print(errs)\n"
        "sys.exit(1 if errs else 0)\" ";
    std::string files;
    Camera c;
    for (const Projection p : {Projection::perspective, Projection::orthographic}) {
        c.projection = p;
        const auto path = testing::scratch_path(p == Projection::perspective ? "p.json" : "o.json");
        write_camera_file(path.string(), c);
        files += " " + path.string();
    }
    files += " " + write_text("min.json", R"({"eye": [0, -3, 0], "look_at": [0, 0, 0]})");
    int n = 0;
    for (const BadFile& bad : bad_files()) {
        const auto path = write_text(fmt::format("bad{}.json", n++), bad.text);
        if (bad.schema_rejects) {
            files += " " + path;
        }
    }
    EXPECT_EQ(std::system((check + GRANARY_CAMERA_SCHEMA + files).c_str()), 0);
}

}  // namespace
}  // namespace granary::render
