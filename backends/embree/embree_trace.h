#pragma once
// One ray through the scene: its first hit, translucent layers composited front to back until
// an opaque one, shading, and (reference quality) shadow and ambient-occlusion rays.

#include "backends/embree/embree_scene.h"
#include "backends/embree/sampling.h"
#include "backends/renderer.h"
#include "backends/shading.h"
#include "scene/camera.h"
#include "scene/framebuffer.h"

#include <embree3/rtcore.h>

#include <cstdint>
#include <limits>

namespace granary::render::embree {

/// What one ray found.
struct RayResult {
    glm::vec3 rgb{0.0f};  // with the background composited in
    float alpha = 0.0f;
    float depth = std::numeric_limits<float>::infinity();
    std::uint32_t object = kNoObject;
    std::uint64_t id = 0;
};

class Tracer {
  public:
    Tracer(const EmbreeScene& scene, const CameraFrame& frame, const RenderSettings& settings,
           float scene_diagonal);

    /// `rh` set up for `ray`: the whole ray from its origin, no hit yet.
    static void start(RTCRayHit& rh, const Ray& ray);
    /// The first intersection of `rh` (set up by `start`), as a packet would find it.
    void intersect(RTCRayHit& rh) const;
    /// Follows a ray whose first intersection is already in `rh` through translucent layers.
    /// Without `shade` only alpha, depth, object and id are found (a reference pixel's centre
    /// ray). With `rng`, shadows and ambient occlusion are traced (reference quality).
    RayResult finish(RTCRayHit& rh, bool shade, SampleRng* rng) const;

    [[nodiscard]] const EmbreeScene& scene() const { return scene_; }

  private:
    glm::vec3 shade(const Surface& s, PrimRef prim, const glm::vec3& dir, SampleRng* rng) const;
    /// Fraction of light along a ray from `origin` that reaches `tfar` (1 open, 0 blocked).
    float transmittance(const glm::vec3& origin, const glm::vec3& dir, float tfar,
                        PrimRef self) const;

    const EmbreeScene& scene_;
    CameraFrame frame_;
    const Lights& lights_;
    shading::LightDirections light_;
    glm::vec3 background_;
    int ao_samples_;
    float ao_length_;
    float offset_scale_;
};

}  // namespace granary::render::embree
