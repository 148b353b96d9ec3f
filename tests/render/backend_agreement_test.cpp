// The OpenGL backend held to the Embree reference on the six agreement scenes, at interactive
// quality: "exact" impostors must meet compare_framebuffers' thresholds; "flat" and "sprite"
// (no depth correction) must show the same particle as Embree wherever the pixel-centre ray is
// not depth-ambiguous, and their other figures are reported. The continuum-overlay scene (slice
// with per-vertex scalars, contour and stream tubes) is held to the exact level. Skips, saying why,
// while the opengl backend is not compiled in or no OpenGL context can be made.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

#include "backends/opengl/no_context_error.h"
#include "backends/registry.h"
#include "core/error.h"
#include "tests/render/agreement_scenes.h"
#include "tests/support/scratch.h"
#include "tests/support/skip_policy.h"

namespace granary::testing {
namespace {

// Whether the opengl backend was compiled in, as the backend table says.
bool opengl_compiled_in() {
    const auto table = render::backend_table();
    return std::any_of(table.begin(), table.end(), [](const render::BackendEntry& e) {
        return e.name == "opengl" && e.compiled_in;
    });
}

void record(const AgreementReport& r) {
    ::testing::Test::RecordProperty("scene", r.scene);
    ::testing::Test::RecordProperty("mode", r.mode);
    ::testing::Test::RecordProperty("id_mismatch_share",
                                    std::to_string(r.compare.id_mismatch_share));
    ::testing::Test::RecordProperty("depth_error_p99", std::to_string(r.compare.depth_error_p99));
    ::testing::Test::RecordProperty("psnr_db", std::to_string(r.compare.psnr_db));
    ::testing::Test::RecordProperty("off_5_share", std::to_string(r.compare.off_5_share));
    ::testing::Test::RecordProperty("id_mismatch_outside_mask",
                                    std::to_string(r.masked.mismatched_outside));
    ::testing::Test::RecordProperty("covered_outside_mask",
                                    std::to_string(r.masked.covered_outside));
    std::printf("[agreement] %s\n", r.summary().c_str());
}

// The whole check of one scene: a skip returns from here, which ends the test. Only a backend
// compiled out or a machine without an OpenGL 4.5 context skips (and fails under
// GRANARY_REQUIRE_ALL=1); any other error of the backend fails the test.
void check_agreement(const AgreementScene& scene, const std::string& mode, AgreementLevel level) {
    if (!opengl_compiled_in()) {
        GRANARY_SKIP_UNLESS_REQUIRED("the opengl backend is not compiled in");
    }
    std::unique_ptr<render::Renderer> gl;
    try {
        gl = render::create_renderer("opengl");
    } catch (const render::NoOpenGLContextError& e) {
        GRANARY_SKIP_UNLESS_REQUIRED(e.what());
    }
    gl->set_scene(scene.scene);
    const render::Framebuffer got = render_agreement_scene(*gl, scene, mode);
    auto embree = render::create_renderer("embree");
    embree->set_scene(scene.scene);
    const render::Framebuffer reference = render_agreement_scene(*embree, scene, "");

    ASSERT_EQ(got.width, scene.width);
    ASSERT_EQ(got.height, scene.height);
    EXPECT_NEAR(got.scene_diagonal, reference.scene_diagonal, 1e-5 * reference.scene_diagonal)
        << "Framebuffer::scene_diagonal is the diagonal of Scene::bounds()";
    const AgreementReport report = judge_agreement(scene, mode, reference, got, level);
    record(report);
    if (!report.passed()) {
        std::string why;
        for (const auto& f : report.failures) {
            why += "\n  ";
            why += f;
        }
        const auto dir = write_comparison_images(scratch_path("agreement"), scene.name + "-" + mode,
                                                 reference, got);
        ADD_FAILURE() << report.summary() << why << "\n  images (reference, rendered, diff) in "
                      << dir.string();
    }
}

class BackendAgreement : public ::testing::TestWithParam<std::string> {
  protected:
    void check(const std::string& mode, AgreementLevel level) {
        check_agreement(agreement_scene(GetParam()), mode, level);
    }
};

TEST_P(BackendAgreement, Exact) {
    // Ray-cast impostors: the same pixels as the ray tracer (for the translucent scene the
    // colour may differ by the sort order of layers; IDs, depth and PSNR still hold).
    check("exact", AgreementLevel::exact);
}

TEST_P(BackendAgreement, Flat) {
    check("flat", AgreementLevel::impostor);
}

TEST_P(BackendAgreement, Sprite) {
    check("sprite", AgreementLevel::impostor);
}

TEST(BackendAgreementOverlay, SliceWithVertexScalarsContourAndStreamTubesExact) {
    // Per-vertex scalars interpolated over each triangle (Embree barycentrically, OpenGL as a
    // vertex attribute) and mapped per pixel in both; tubes with one colour and per-point
    // scalars. IDs, depth, PSNR and the off-by-5 share all at compare_framebuffers' defaults.
    check_agreement(continuum_overlay_scene(), "exact", AgreementLevel::exact);
}

INSTANTIATE_TEST_SUITE_P(Scenes, BackendAgreement, ::testing::ValuesIn(agreement_scene_names()),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                             std::string name = p.param;
                             std::replace(name.begin(), name.end(), '-', '_');
                             return name;
                         });

}  // namespace
}  // namespace granary::testing
