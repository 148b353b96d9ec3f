#include "backends/embree/embree_trace.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace granary::render::embree {

namespace {

constexpr float kInfinity = std::numeric_limits<float>::infinity();

float max_abs(const glm::vec3& v) {
    return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
}

}  // namespace

Tracer::Tracer(const EmbreeScene& scene, const CameraFrame& frame, const RenderSettings& settings,
               float scene_diagonal)
    : scene_(scene),
      frame_(frame),
      lights_(scene.source().lights),
      light_(shading::light_directions(scene.source().lights, frame)),
      background_(scene.source().background),
      ao_samples_(settings.ao_samples),
      ao_length_(settings.ao_distance * scene_diagonal),
      offset_scale_(scene_diagonal) {}

void Tracer::start(RTCRayHit& rh, const Ray& ray) {
    rh.ray.org_x = ray.origin.x;
    rh.ray.org_y = ray.origin.y;
    rh.ray.org_z = ray.origin.z;
    rh.ray.tnear = 0.0f;
    rh.ray.dir_x = ray.direction.x;
    rh.ray.dir_y = ray.direction.y;
    rh.ray.dir_z = ray.direction.z;
    rh.ray.time = 0.0f;
    rh.ray.tfar = kInfinity;
    rh.ray.mask = ~0u;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

void Tracer::intersect(RTCRayHit& rh) const {
    RayContext context(RTC_INTERSECT_CONTEXT_FLAG_COHERENT);
    rtcIntersect1(scene_.handle(), &context.embree, &rh);
}

RayResult Tracer::finish(RTCRayHit& rh, bool shade_hits, SampleRng* rng) const {
    RayContext context(RTC_INTERSECT_CONTEXT_FLAG_COHERENT);
    const glm::vec3 origin(rh.ray.org_x, rh.ray.org_y, rh.ray.org_z);
    const glm::vec3 dir(rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z);
    shading::Composite composite;
    RayResult result;
    for (int layer = 0; layer < shading::kMaxLayers; ++layer) {
        if (layer > 0) {
            rtcIntersect1(scene_.handle(), &context.embree, &rh);
        }
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
            break;
        }
        const Surface s = scene_.surface(rh);
        const PrimRef prim{rh.hit.geomID, rh.hit.primID};
        const bool opaque = shading::is_opaque(s.opacity);
        const glm::vec3 color = shade_hits ? shade(s, prim, dir, rng) : glm::vec3(0.0f);
        composite.add(color, opaque ? 1.0f : s.opacity);
        if (opaque) {
            composite.alpha = 1.0f;
            // Along the view axis, for both projections (an orthographic ray starts on the
            // plane through the eye, so its t is already the depth).
            result.depth = glm::dot(origin - frame_.eye, frame_.forward) +
                           rh.ray.tfar * glm::dot(dir, frame_.forward);
            result.object = s.object;
            result.id = s.id;
            break;
        }
        if (composite.saturated() || !context.mark_done(prim)) {
            break;
        }
        // On from this hit: the filter skips the primitives already composited, so a sphere's
        // far side and coincident hits of other primitives are handled alike.
        rh.ray.tnear = rh.ray.tfar;
        rh.ray.tfar = kInfinity;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    }
    result.rgb = composite.over(background_);
    result.alpha = composite.alpha;
    return result;
}

glm::vec3 Tracer::shade(const Surface& s, PrimRef prim, const glm::vec3& dir,
                        SampleRng* rng) const {
    shading::Occlusion occlusion;
    if (rng != nullptr) {
        // Secondary rays leave from just above the surface, and never see the primitive they
        // leave: the offset only has to cover neighbouring tube segments at a joint.
        const float offset = 1e-5f * (offset_scale_ + max_abs(s.position));
        const glm::vec3 origin = s.position + offset * s.normal;
        if (lights_.key_intensity > 0.0f && glm::dot(s.normal, light_.key) > 0.0f) {
            occlusion.shadow = transmittance(origin, light_.key, kInfinity, prim);
        }
        if (ao_samples_ > 0 && ao_length_ > 0.0f) {
            float open = 0.0f;
            for (int i = 0; i < ao_samples_; ++i) {
                const float u1 = rng->uniform();
                const float u2 = rng->uniform();
                open += transmittance(origin, cosine_direction(s.normal, u1, u2), ao_length_, prim);
            }
            occlusion.ao = open / static_cast<float>(ao_samples_);
        }
    }
    return shading::shade(s.base, s.normal, -dir, light_, lights_, occlusion);
}

float Tracer::transmittance(const glm::vec3& origin, const glm::vec3& dir, float tfar,
                            PrimRef self) const {
    RayContext context(RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT);
    context.self = self;
    RTCRay ray{};
    ray.org_x = origin.x;
    ray.org_y = origin.y;
    ray.org_z = origin.z;
    ray.tnear = 0.0f;
    ray.dir_x = dir.x;
    ray.dir_y = dir.y;
    ray.dir_z = dir.z;
    ray.tfar = tfar;
    ray.mask = ~0u;
    rtcOccluded1(scene_.handle(), &context.embree, &ray);
    // Embree marks a blocked ray with tfar = -inf; the filter keeps the translucent product.
    return ray.tfar < 0.0f ? 0.0f : context.transmittance;
}

}  // namespace granary::render::embree
