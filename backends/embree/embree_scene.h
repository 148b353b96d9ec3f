#pragma once
// A granary Scene as one Embree scene: a geometry per non-empty element (particle batches share
// their sphere arrays with Embree; meshes and tubes are copied into Embree's padded buffers),
// the map back from Embree's geometry and primitive IDs to elements and items, and the filter
// functions through which transparency and shadows see per-item opacity.

#include "backends/embree/embree_device.h"
#include "backends/shading.h"
#include "scene/colormap.h"
#include "scene/scene.h"

#include <embree3/rtcore.h>
#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace granary::render::embree {

enum class Kind : std::uint8_t { particles, mesh, tubes };

/// One scene element as Embree sees it (its geomID is its index in EmbreeScene's table).
struct Element {
    Kind kind = Kind::particles;
    std::uint32_t object = 0;  // Framebuffer::object
    const ParticleBatch* particles = nullptr;
    const TriangleMesh* mesh = nullptr;
    const TubeSet* tubes = nullptr;
    const ColorMap* colormap = nullptr;  // set when the element is coloured by a scalar
    /// Tubes: the first point of each segment (Embree's index buffer) and its line.
    std::vector<std::uint32_t> segment_start;
    std::vector<std::uint32_t> segment_line;
    /// Whether some item may have opacity below 1 (the intersection filter is installed).
    bool translucent = false;

    [[nodiscard]] float opacity(std::uint32_t prim) const;
};

/// A primitive of the scene: Embree's geometry and primitive IDs.
struct PrimRef {
    unsigned geom;
    unsigned prim;
    friend bool operator==(const PrimRef&, const PrimRef&) = default;
};

/// A ray's state as the filter functions see it. Embree passes the context's address to the
/// filters, so `embree` must be the first member (and the struct standard-layout).
struct RayContext {
    RTCIntersectContext embree;
    /// Translucent primitives already composited (intersection) or counted (occlusion): each
    /// contributes once per ray however many times the ray crosses its surface. Only the first
    /// done_count entries are set (a context is made per ray; clearing 512 bytes would show).
    std::array<PrimRef, shading::kMaxLayers> done;
    int done_count = 0;
    /// Occlusion rays: the primitive the ray leaves (never its own occluder) and the fraction
    /// of light that passes the translucent primitives met so far.
    PrimRef self{RTC_INVALID_GEOMETRY_ID, RTC_INVALID_GEOMETRY_ID};
    float transmittance = 1.0f;

    explicit RayContext(RTCIntersectContextFlags flags);
    [[nodiscard]] bool is_done(PrimRef p) const;
    /// False when the list is full.
    bool mark_done(PrimRef p);
};

/// A hit ready for shading.
struct Surface {
    glm::vec3 position;
    glm::vec3 normal;  // unit length, facing the ray's origin
    glm::vec3 base;    // linear RGB
    float opacity;
    std::uint32_t object;
    std::uint64_t id;
};

class EmbreeScene {
  public:
    /// Builds and commits the scene; `scene` must be valid and outlive this object.
    EmbreeScene(const Device& device, const Scene& scene);
    ~EmbreeScene();
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    [[nodiscard]] RTCScene handle() const { return scene_; }
    [[nodiscard]] const Scene& source() const { return source_; }
    [[nodiscard]] const Element& element(unsigned geom) const { return elements_[geom]; }
    /// The surface at a valid hit of `rayhit`.
    [[nodiscard]] Surface surface(const RTCRayHit& rayhit) const;

  private:
    const Scene& source_;
    RTCScene scene_ = nullptr;
    std::vector<Element> elements_;
};

}  // namespace granary::render::embree
