#pragma once
// The scenes and measures that hold a rasterising backend (opengl: exact, flat and sprite
// impostors) to the Embree reference at interactive quality. The scenes are small enough for
// Mesa's software rasteriser; the ambiguity mask says where impostors without depth correction
// may legitimately show a different particle than the exact ray cast.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "backends/renderer.h"
#include "scene/camera.h"
#include "scene/framebuffer.h"
#include "scene/framebuffer_compare.h"
#include "scene/scene.h"

namespace granary::testing {

struct AgreementScene {
    std::string name;  // file-name safe, e.g. "ribbon-blender"
    render::Scene scene;
    render::Camera camera;  // used as given (already fitted)
    int width = 0, height = 0;
};

/// The six scenes of the validation, in this order: ribbon-blender, dense-overlap,
/// spheres-cut-mesh, perspective-close-up, orthographic, transparency.
std::vector<AgreementScene> agreement_scenes();
/// The scene called `name`; throws ValueError naming the valid ones otherwise.
AgreementScene agreement_scene(const std::string& name);
/// The names of agreement_scenes(), in order (cheap: builds nothing).
std::vector<std::string> agreement_scene_names();
/// The continuum-overlay scene (agreement_overlay_scene.cpp): a slice mesh with per-vertex
/// scalars, contour and stream tubes, a closed surface, particles. Judged at the exact level
/// only: the ambiguity mask does not model tubes.
AgreementScene continuum_overlay_scene();

/// Per pixel (row 0 top, index y * width + x), 1 where the pixel-centre ray is ambiguous for
/// impostors without depth correction: two drawn items (spheres of opacity > 0 as entry-exit
/// intervals, mesh crossings as points) overlap in depth along the ray. Items that start behind
/// the exit of the first opaque item are hidden and ignored. Tube sets are refused (ValueError).
std::vector<std::uint8_t> ambiguous_pixels(const render::Scene& scene, const render::Camera& camera,
                                           int width, int height);

/// What the pixel-centre ray sees first as an opaque item, composited as backends/README.md
/// says (translucent layers in entry order; the ray stops at 0.999 opacity or after 64 layers):
/// the harness's own ray cast, to check the harness against a renderer's ID buffer.
struct PixelHit {
    std::uint32_t object = render::kNoObject;
    std::uint64_t id = 0;
    /// Translucent layers reached 0.999 before any opaque hit (so there is no object).
    bool saturated = false;
};
std::vector<PixelHit> first_opaque_hits(const render::Scene& scene, const render::Camera& camera,
                                        int width, int height);

/// A model of impostors without depth correction, to check that the ambiguity mask covers what
/// they get wrong: the exact silhouette of each sphere drawn at one depth, that of its centre or
/// of its front point; meshes exact; the nearest opaque item wins (translucent ones own no ID).
enum class ImpostorDepth { centre, front };
std::vector<PixelHit> impostor_hits(const render::Scene& scene, const render::Camera& camera,
                                    int width, int height, ImpostorDepth depth);

/// Pixels within `radius` pixels (Euclidean, between pixel centres) of a set one.
std::vector<std::uint8_t> dilate(const std::vector<std::uint8_t>& mask, int width, int height,
                                 int radius);

/// Writes <dir>/<name>-reference.png, <name>-rendered.png and <name>-diff.png
/// (render::diff_image_rgb8) and returns `dir`.
std::filesystem::path write_comparison_images(const std::filesystem::path& dir,
                                              const std::string& name,
                                              const render::Framebuffer& reference,
                                              const render::Framebuffer& rendered);

/// Covered pixels (object set in either framebuffer) and those whose (object, id) differ,
/// outside the mask and inside it.
struct MaskedIdAgreement {
    std::size_t covered_outside = 0, mismatched_outside = 0, covered_inside = 0,
                mismatched_inside = 0;
};
MaskedIdAgreement masked_id_agreement(const render::Framebuffer& reference,
                                      const render::Framebuffer& rendered,
                                      const std::vector<std::uint8_t>& mask);

// ---- Judging a rendering against the reference (shared by the agreement test and its
// Embree-against-Embree sanity check) ----

/// exact: the thresholds of compare_framebuffers; impostor (flat, sprite): IDs must agree
/// outside the dilated ambiguity mask, the rest is only reported.
enum class AgreementLevel { exact, impostor };

/// Impostor errors start where the pixel-centre ray is ambiguous. The opengl backend's flat and
/// sprite modes draw each disc at its centre's depth (c_z): modelled (impostor_hits, centre
/// depth), no pixel outside the mask errs even with a 1-pixel dilation, which is kept for the
/// rasteriser's rounding at disc edges. (At the front depth c_z - r errors would spread up to
/// 5 pixels from the mask: 0.8 % of spheres-cut-mesh's covered pixels with 2.)
inline constexpr int kAmbiguityDilation = 1;
/// Least share of covered pixels outside the dilated mask that must show the same item.
inline constexpr double kMinIdAgreementOutsideMask = 0.995;

/// The thresholds the exact level holds `scene` to: compare_framebuffers' defaults for ID share,
/// depth p99 and PSNR; the off-by-5 share only for scenes without translucent items (elsewhere
/// the sort order of translucent layers may move single pixels by more than 5 codes).
render::CompareThresholds exact_thresholds(const AgreementScene& scene);

struct AgreementReport {
    std::string scene;
    std::string mode;
    render::CompareResult compare;
    MaskedIdAgreement masked;
    std::size_t ambiguous = 0;          // pixels in the dilated mask
    std::vector<std::string> failures;  // empty when the level's requirements hold
    [[nodiscard]] bool passed() const { return failures.empty(); }
    /// One line with every figure, for the test log.
    [[nodiscard]] std::string summary() const;
};

/// Compares `rendered` (of `scene`, in `mode`) with `reference` at `level`.
AgreementReport judge_agreement(const AgreementScene& scene, const std::string& mode,
                                const render::Framebuffer& reference,
                                const render::Framebuffer& rendered, AgreementLevel level);

/// Renders `scene` with `renderer` (already given the scene) at interactive quality in `mode`.
render::Framebuffer render_agreement_scene(render::Renderer& renderer, const AgreementScene& scene,
                                           const std::string& mode);

}  // namespace granary::testing
