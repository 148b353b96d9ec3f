#include "backends/embree/embree_scene.h"

#include "core/error.h"

#include <fmt/format.h>
#include <glm/geometric.hpp>
#include <glm/vec4.hpp>

#include <algorithm>
#include <cstring>
#include <type_traits>

namespace granary::render::embree {

static_assert(std::is_standard_layout_v<RayContext>,
              "filters cast Embree's context pointer back to RayContext");
static_assert(sizeof(glm::vec4) == 16, "spheres are shared with Embree as float4");

RayContext::RayContext(RTCIntersectContextFlags flags) {
    rtcInitIntersectContext(&embree);
    embree.flags = flags;
}

bool RayContext::is_done(PrimRef p) const {
    for (int i = 0; i < done_count; ++i) {
        if (done[static_cast<std::size_t>(i)] == p) {
            return true;
        }
    }
    return false;
}

bool RayContext::mark_done(PrimRef p) {
    if (done_count == static_cast<int>(done.size())) {
        return false;
    }
    done[static_cast<std::size_t>(done_count++)] = p;
    return true;
}

float Element::opacity(std::uint32_t prim) const {
    switch (kind) {
        case Kind::particles:
            return shading::item_opacity(particles->opacity, prim);
        case Kind::mesh:
            return mesh->opacity;
        case Kind::tubes:
            break;
    }
    return 1.0f;
}

namespace {

RayContext& context_of(const RTCFilterFunctionNArguments* args) {
    return *reinterpret_cast<RayContext*>(args->context);
}

// Intersection rays see through invisible items and through translucent ones they have
// already composited; installed only on elements that can be translucent.
void intersect_filter(const RTCFilterFunctionNArguments* args) {
    const auto& element = *static_cast<const Element*>(args->geometryUserPtr);
    const RayContext& context = context_of(args);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) {
            continue;
        }
        const PrimRef p{RTCHitN_geomID(args->hit, args->N, i),
                        RTCHitN_primID(args->hit, args->N, i)};
        if (element.opacity(p.prim) <= 0.0f || context.is_done(p)) {
            args->valid[i] = 0;
        }
    }
}

// Occlusion rays (single rays only) gather transmittance: an opaque item ends the ray, a
// translucent one lets 1 - opacity of the light through, once, and the search goes on.
void occluded_filter(const RTCFilterFunctionNArguments* args) {
    const auto& element = *static_cast<const Element*>(args->geometryUserPtr);
    RayContext& context = context_of(args);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) {
            continue;
        }
        const PrimRef p{RTCHitN_geomID(args->hit, args->N, i),
                        RTCHitN_primID(args->hit, args->N, i)};
        if (p == context.self || context.is_done(p)) {
            args->valid[i] = 0;
            continue;
        }
        const float a = element.opacity(p.prim);
        if (shading::is_opaque(a) || !context.mark_done(p)) {
            context.transmittance = 0.0f;  // accept: the ray is blocked
            continue;
        }
        context.transmittance *= 1.0f - a;
        args->valid[i] = 0;
    }
}

const ColorMap* colormap_of(const Coloring& c) {
    return c.scalar.empty() ? nullptr : &ColorMap::named(c.mapping.colormap);
}

template <typename T>
T* new_buffer(RTCGeometry geom, RTCBufferType type, RTCFormat format, std::size_t count) {
    return static_cast<T*>(rtcSetNewGeometryBuffer(geom, type, 0, format, sizeof(T), count));
}

RTCGeometry sphere_geometry(const Device& device, const ParticleBatch& b) {
    RTCGeometry g = rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_SPHERE_POINT);
    // No copy: Embree reads the batch's float4 array, whose 16-byte elements satisfy its rule
    // that the last element be readable as 16 bytes.
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, b.spheres.data(), 0,
                               sizeof(glm::vec4), b.spheres.size());
    return g;
}

RTCGeometry mesh_geometry(const Device& device, const TriangleMesh& m) {
    RTCGeometry g = rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
    // Copied: a glm::vec3 array lacks the padding Embree needs after its last element.
    auto* v =
        new_buffer<glm::vec3>(g, RTC_BUFFER_TYPE_VERTEX, RTC_FORMAT_FLOAT3, m.vertices.size());
    auto* t =
        new_buffer<glm::uvec3>(g, RTC_BUFFER_TYPE_INDEX, RTC_FORMAT_UINT3, m.triangles.size());
    if (v != nullptr && t != nullptr) {
        std::copy(m.vertices.begin(), m.vertices.end(), v);
        std::copy(m.triangles.begin(), m.triangles.end(), t);
    }
    return g;
}

void find_segments(const TubeSet& s, Element& e) {
    for (std::size_t line = 0; line < s.line_count(); ++line) {
        for (std::uint32_t i = s.line_starts[line]; i + 1 < s.line_starts[line + 1]; ++i) {
            e.segment_start.push_back(i);
            e.segment_line.push_back(static_cast<std::uint32_t>(line));
        }
    }
}

RTCGeometry tube_geometry(const Device& device, const TubeSet& s, const Element& e) {
    RTCGeometry g = rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE);
    auto* v = new_buffer<glm::vec4>(g, RTC_BUFFER_TYPE_VERTEX, RTC_FORMAT_FLOAT4, s.points.size());
    auto* idx = new_buffer<std::uint32_t>(g, RTC_BUFFER_TYPE_INDEX, RTC_FORMAT_UINT,
                                          e.segment_start.size());
    // Neighbour flags make joints inside a line seamless and give its two ends round caps.
    auto* flags = new_buffer<std::uint8_t>(g, RTC_BUFFER_TYPE_FLAGS, RTC_FORMAT_UCHAR,
                                           e.segment_start.size());
    if (v == nullptr || idx == nullptr || flags == nullptr) {
        return g;
    }
    for (std::size_t i = 0; i < s.points.size(); ++i) {
        v[i] = glm::vec4(s.points[i], s.radius);
    }
    for (std::size_t k = 0; k < e.segment_start.size(); ++k) {
        const std::uint32_t start = e.segment_start[k];
        const std::uint32_t line = e.segment_line[k];
        idx[k] = start;
        std::uint8_t f = 0;
        if (start > s.line_starts[line]) {
            f |= RTC_CURVE_FLAG_NEIGHBOR_LEFT;
        }
        if (start + 2 < s.line_starts[line + 1]) {
            f |= RTC_CURVE_FLAG_NEIGHBOR_RIGHT;
        }
        flags[k] = f;
    }
    return g;
}

bool may_be_translucent(const Opacity& o) {
    if (o.scalar.empty()) {
        return o.opacity < 1.0f;
    }
    return std::min(o.mapping.opacity_lo, o.mapping.opacity_hi) < 1.0f;
}

}  // namespace

EmbreeScene::EmbreeScene(const Device& device, const Scene& scene) : source_(scene) {
    scene_ = rtcNewScene(device.get());
    device.check("creating a scene");
    try {
        rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_MEDIUM);
        elements_.resize(scene.particles.size() + scene.meshes.size() + scene.tubes.size());
        std::size_t next = 0;
        // Adds element `e` as geometry `g` under its index, so a geomID maps straight back.
        const auto attach = [&](RTCGeometry g, Element& e, bool visible, std::string_view what) {
            device.check(what);
            const auto id = static_cast<unsigned>(&e - elements_.data());
            rtcSetGeometryUserData(g, &e);
            if (e.translucent) {
                rtcSetGeometryIntersectFilterFunction(g, &intersect_filter);
            }
            rtcSetGeometryOccludedFilterFunction(g, &occluded_filter);
            rtcCommitGeometry(g);
            if (visible) {
                rtcAttachGeometryByID(scene_, g, id);
            }
            rtcReleaseGeometry(g);
            device.check(what);
        };
        for (std::size_t i = 0; i < scene.particles.size(); ++i, ++next) {
            const ParticleBatch& b = scene.particles[i];
            Element& e = elements_[next];
            e.kind = Kind::particles;
            e.object = scene.object_of_particles(i);
            e.particles = &b;
            e.colormap = colormap_of(b.coloring);
            e.translucent = may_be_translucent(b.opacity);
            const bool invisible = b.opacity.scalar.empty() && b.opacity.opacity <= 0.0f;
            if (b.size() > 0) {
                attach(sphere_geometry(device, b), e, !invisible,
                       fmt::format("adding particle batch {}", i));
            }
        }
        for (std::size_t i = 0; i < scene.meshes.size(); ++i, ++next) {
            const TriangleMesh& m = scene.meshes[i];
            Element& e = elements_[next];
            e.kind = Kind::mesh;
            e.object = scene.object_of_mesh(i);
            e.mesh = &m;
            e.colormap =
                m.scalar_colored() ? &ColorMap::named(m.coloring.mapping.colormap) : nullptr;
            e.translucent = m.opacity < 1.0f;
            if (!m.triangles.empty()) {
                attach(mesh_geometry(device, m), e, m.opacity > 0.0f,
                       fmt::format("adding mesh {}", i));
            }
        }
        for (std::size_t i = 0; i < scene.tubes.size(); ++i, ++next) {
            const TubeSet& s = scene.tubes[i];
            Element& e = elements_[next];
            e.kind = Kind::tubes;
            e.object = scene.object_of_tubes(i);
            e.tubes = &s;
            e.colormap = colormap_of(s.coloring);
            find_segments(s, e);
            // Lines of a single point have no segment and draw nothing.
            if (!e.segment_start.empty()) {
                attach(tube_geometry(device, s, e), e, true, fmt::format("adding tube set {}", i));
            }
        }
        rtcCommitScene(scene_);
        device.check("building the scene's bounding volume hierarchy");
    } catch (...) {
        rtcReleaseScene(scene_);
        throw;
    }
}

EmbreeScene::~EmbreeScene() {
    rtcReleaseScene(scene_);
}

Surface EmbreeScene::surface(const RTCRayHit& rh) const {
    const Element& e = elements_[rh.hit.geomID];
    const unsigned prim = rh.hit.primID;
    const glm::vec3 org(rh.ray.org_x, rh.ray.org_y, rh.ray.org_z);
    const glm::vec3 dir(rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z);
    Surface s{};
    s.position = org + rh.ray.tfar * dir;
    s.object = e.object;
    s.opacity = e.opacity(prim);
    glm::vec3 n;
    switch (e.kind) {
        case Kind::particles: {
            const glm::vec4& sphere = e.particles->spheres[prim];
            // Exact, where Embree's Ng carries the rounding of its intersection.
            n = (s.position - glm::vec3(sphere)) / sphere.w;
            s.base = shading::item_color(e.particles->coloring, e.colormap, prim);
            s.id = e.particles->id(prim);
            break;
        }
        case Kind::mesh:
            n = glm::vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
            s.base = shading::mesh_color(*e.mesh, e.colormap, prim, rh.hit.u, rh.hit.v);
            s.id = prim;
            break;
        case Kind::tubes: {
            n = glm::vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
            const std::uint32_t start = e.segment_start[prim];
            const float u = std::clamp(rh.hit.u, 0.0f, 1.0f);
            s.base =
                shading::interpolated_color(e.tubes->coloring, e.colormap, start, start + 1, u);
            s.id = e.segment_line[prim];
            break;
        }
    }
    const float length = glm::length(n);
    n = length > 0.0f ? n / length : -dir;
    s.normal = shading::facing(n, -dir);
    return s;
}

}  // namespace granary::render::embree
