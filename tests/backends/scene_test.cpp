// Scene validation: every malformed element is refused with a message naming it and the fault.
#include "scene/scene.h"

#include "core/error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace granary::render {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

std::string validate_error(const Scene& scene) {
    try {
        scene.validate();
    } catch (const ValueError& e) {
        return e.what();
    }
    return "";
}

Scene one_batch() {
    Scene s;
    ParticleBatch b;
    b.name = "beads";
    b.spheres = {{0, 0, 0, 0.1f}, {1, 0, 0, 0.2f}};
    s.particles.push_back(b);
    return s;
}

TEST(SceneValidate, AcceptsWellFormedElements) {
    Scene s = one_batch();
    TriangleMesh m;
    m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.triangles = {{0, 1, 2}};
    s.meshes.push_back(m);
    TubeSet t;
    t.points = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
    t.line_starts = {0, 2, 3};
    s.tubes.push_back(t);
    s.tubes.push_back(TubeSet{});  // empty, no line_starts
    EXPECT_NO_THROW(s.validate());
}

TEST(SceneValidate, ParticleErrorsNameTheBatch) {
    Scene s = one_batch();
    s.particles[0].spheres[1].w = -1.0f;
    EXPECT_THAT(validate_error(s), AllOf(HasSubstr("particle batch 0 'beads'"),
                                         HasSubstr("radius of particle 1 is -1")));
    s = one_batch();
    s.particles[0].spheres[0].w = std::numeric_limits<float>::infinity();
    EXPECT_THAT(validate_error(s), HasSubstr("radius of particle 0 is inf"));
    s = one_batch();
    s.particles[0].spheres[1].y = std::nanf("");
    EXPECT_THAT(validate_error(s), HasSubstr("position of particle 1 is not finite"));
    s = one_batch();
    s.particles[0].ids = {1, 2, 3};
    EXPECT_THAT(validate_error(s), HasSubstr("3 IDs for 2 particles"));
    s = one_batch();
    s.particles[0].coloring.colors = {{1, 0, 0}};
    EXPECT_THAT(validate_error(s), HasSubstr("1 colours for 2 particles"));
    s = one_batch();
    s.particles[0].coloring.scalar = {1, 2, 3};
    EXPECT_THAT(validate_error(s), HasSubstr("3 scalar values for 2 particles"));
    s = one_batch();
    s.particles[0].coloring.scalar = {1, 2};
    s.particles[0].coloring.colors = {{1, 0, 0}, {0, 1, 0}};
    EXPECT_THAT(validate_error(s), HasSubstr("both per-item colours and a scalar"));
    s = one_batch();
    s.particles[0].opacity.scalar = {0.5f};
    EXPECT_THAT(validate_error(s), HasSubstr("1 opacity scalar values for 2 particles"));
    s = one_batch();
    s.particles[0].opacity.opacity = 1.5f;
    EXPECT_THAT(validate_error(s), HasSubstr("opacity 1.5 is outside [0, 1]"));
}

TEST(SceneValidate, UnknownColourMapListsTheValidOnes) {
    Scene s = one_batch();
    s.particles[0].coloring.scalar = {1, 2};
    s.particles[0].coloring.mapping.colormap = "viridian";
    EXPECT_THAT(validate_error(s), AllOf(HasSubstr("particle batch 0 'beads'"),
                                         HasSubstr("viridian"), HasSubstr("viridis")));
    // The map is only looked up when a scalar uses it.
    s.particles[0].coloring.scalar.clear();
    EXPECT_NO_THROW(s.validate());
}

TEST(SceneValidate, MeshAndTubeErrorsNameTheElement) {
    Scene s;
    TriangleMesh m;
    m.name = "drum";
    m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    s.meshes.push_back(m);
    EXPECT_THAT(validate_error(s),
                AllOf(HasSubstr("mesh 0 'drum'"),
                      HasSubstr("triangle 1 (0, 2, 3) indexes past the 3 vertices")));
    s.meshes[0].triangles.pop_back();
    s.meshes[0].opacity = -0.1f;
    EXPECT_THAT(validate_error(s), HasSubstr("opacity -0.1 is outside [0, 1]"));

    Scene t;
    t.meshes.push_back(TriangleMesh{});
    TubeSet tubes;
    tubes.name = "paths";
    tubes.points = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
    tubes.line_starts = {0, 2};
    t.tubes.push_back(tubes);
    EXPECT_THAT(validate_error(t),
                AllOf(HasSubstr("tube set 0 'paths'"),
                      HasSubstr("line_starts ends at 2, not at the point count 3")));
    t.tubes[0].line_starts = {0, 2, 1, 3};
    EXPECT_THAT(validate_error(t), HasSubstr("line_starts decreases at entry 2 (1 after 2)"));
    t.tubes[0].line_starts = {1, 3};
    EXPECT_THAT(validate_error(t), HasSubstr("line_starts begins at 1, not 0"));
    t.tubes[0].line_starts = {};
    EXPECT_THAT(validate_error(t), HasSubstr("3 points but no line_starts"));
    t.tubes[0].line_starts = {0, 3};
    t.tubes[0].radius = 0.0f;
    EXPECT_THAT(validate_error(t), HasSubstr("radius is 0 (must be > 0 and finite)"));
    t.tubes[0].radius = 0.1f;
    t.tubes[0].coloring.scalar = {1, 2};
    EXPECT_THAT(validate_error(t), HasSubstr("2 scalar values for 3 points"));
}

TEST(SceneValidate, VertexScalarsNeedOnePerVertexAndNoOtherColouring) {
    Scene s;
    TriangleMesh m;
    m.name = "slice";
    m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.triangles = {{0, 1, 2}};
    m.vertex_scalar = {0.0f, 1.0f, 2.0f};
    s.meshes.push_back(m);
    EXPECT_EQ(validate_error(s), "");
    EXPECT_TRUE(s.meshes[0].scalar_colored());
    s.meshes[0].vertex_scalar.pop_back();
    EXPECT_THAT(validate_error(s), AllOf(HasSubstr("mesh 0 'slice'"),
                                         HasSubstr("2 vertex scalar values for 3 vertices")));
    s.meshes[0].vertex_scalar = {0.0f, 1.0f, 2.0f};
    s.meshes[0].coloring.scalar = {5.0f};
    EXPECT_THAT(validate_error(s), HasSubstr("both per-vertex scalars and per-triangle colouring"));
    s.meshes[0].coloring.scalar.clear();
    s.meshes[0].coloring.mapping.colormap = "nope";
    EXPECT_THAT(validate_error(s), HasSubstr("nope"));
    s.meshes[0].coloring.mapping = {"viridis", 0.0f, std::numeric_limits<float>::infinity()};
    EXPECT_THAT(validate_error(s), HasSubstr("is not finite"));
}

TEST(SceneValidate, ElementValidateNamesKindAndName) {
    ParticleBatch b;
    b.name = "fines";
    b.spheres = {{0, 0, 0, 0}};
    try {
        b.validate();
        FAIL() << "no exception";
    } catch (const ValueError& e) {
        EXPECT_THAT(e.what(), HasSubstr("particle batch 'fines': radius of particle 0 is 0"));
    }
}

TEST(SceneBounds, IncludeRadiiAndEveryElement) {
    Scene s;
    EXPECT_TRUE(s.bounds().empty());
    EXPECT_EQ(s.bounds().diagonal(), 0.0f);
    ParticleBatch b;
    b.spheres = {{0, 0, 0, 1}, {4, 0, 0, 0.5f}};
    s.particles.push_back(b);
    TriangleMesh m;
    m.vertices = {{0, 6, 0}};
    s.meshes.push_back(m);
    TubeSet t;
    t.points = {{0, 0, -3}};
    t.line_starts = {0, 1};
    t.radius = 0.25f;
    s.tubes.push_back(t);
    const Bounds bb = s.bounds();
    EXPECT_EQ(bb.lo, glm::vec3(-1, -1, -3.25f));
    EXPECT_EQ(bb.hi, glm::vec3(4.5f, 6, 1));
    EXPECT_FLOAT_EQ(bb.diagonal(), std::sqrt(5.5f * 5.5f + 7 * 7 + 4.25f * 4.25f));
    EXPECT_EQ(bb.center(), glm::vec3(1.75f, 2.5f, -1.125f));
}

}  // namespace
}  // namespace granary::render
