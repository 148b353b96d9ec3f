// The image loop: tiles in parallel, interactive primary rays as packets, reference pixels as
// several jittered samples plus a centre ray for depth and IDs.

#include "backends/embree/embree_renderer.h"

#include "backends/embree/embree_device.h"
#include "backends/embree/embree_scene.h"
#include "backends/embree/embree_trace.h"
#include "backends/embree/sampling.h"
#include "core/error.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>

namespace granary::render {

using embree::RayResult;
using embree::Tracer;

namespace {

// Embree's allocations and frees as it reports them (from any of its threads).
struct MemoryCounter {
    std::atomic<std::int64_t> current{0};
    std::atomic<std::int64_t> peak{0};

    static bool monitor(void* self, ssize_t bytes, bool /*post*/) {
        auto& c = *static_cast<MemoryCounter*>(self);
        const std::int64_t now = c.current.fetch_add(bytes) + bytes;
        std::int64_t seen = c.peak.load();
        while (now > seen && !c.peak.compare_exchange_weak(seen, now)) {
        }
        return true;  // never refuse an allocation
    }
    void restart_peak() { peak.store(current.load()); }
};

std::size_t bytes_of(const std::atomic<std::int64_t>& v) {
    return static_cast<std::size_t>(std::max<std::int64_t>(0, v.load()));
}

}  // namespace

struct EmbreeRenderer::Impl {
    // Before the device, which reports frees to it until it is released.
    MemoryCounter memory;
    embree::Device device;
    std::unique_ptr<embree::EmbreeScene> scene;
    float diagonal = 0.0f;
    double build_seconds = 0.0;

    Impl() { rtcSetDeviceMemoryMonitorFunction(device.get(), &MemoryCounter::monitor, &memory); }
};

namespace {

enum class PrimaryRays { packets, single };

// Square tiles keep a tile's rays coherent; 4 × 4 blocks are the 16-ray packets.
constexpr int kTile = 16;
constexpr int kBlock = 4;
constexpr int kPacket = kBlock * kBlock;

struct TileRange {
    int x0, y0, x1, y1;
};

void store(Framebuffer& out, int x, int y, const RayResult& r) {
    const std::size_t i = out.index(x, y);
    out.rgba[4 * i + 0] = r.rgb.r;
    out.rgba[4 * i + 1] = r.rgb.g;
    out.rgba[4 * i + 2] = r.rgb.b;
    out.rgba[4 * i + 3] = r.alpha;
    out.depth[i] = r.depth;
    out.object[i] = r.object;
    out.id[i] = r.id;
}

Ray centre_ray(const CameraFrame& frame, const Framebuffer& out, int x, int y) {
    return primary_ray(frame, out.width, out.height, static_cast<float>(x) + 0.5f,
                       static_cast<float>(y) + 0.5f);
}

// Lane k of a packet as a single ray and hit, for the rest of its walk.
void unpack(const RTCRayHit16& p, int k, RTCRayHit& rh) {
    const auto i = static_cast<std::size_t>(k);
    rh.ray.org_x = p.ray.org_x[i];
    rh.ray.org_y = p.ray.org_y[i];
    rh.ray.org_z = p.ray.org_z[i];
    rh.ray.tnear = p.ray.tnear[i];
    rh.ray.dir_x = p.ray.dir_x[i];
    rh.ray.dir_y = p.ray.dir_y[i];
    rh.ray.dir_z = p.ray.dir_z[i];
    rh.ray.time = p.ray.time[i];
    rh.ray.tfar = p.ray.tfar[i];
    rh.ray.mask = p.ray.mask[i];
    rh.ray.id = p.ray.id[i];
    rh.ray.flags = p.ray.flags[i];
    rh.hit.Ng_x = p.hit.Ng_x[i];
    rh.hit.Ng_y = p.hit.Ng_y[i];
    rh.hit.Ng_z = p.hit.Ng_z[i];
    rh.hit.u = p.hit.u[i];
    rh.hit.v = p.hit.v[i];
    rh.hit.primID = p.hit.primID[i];
    rh.hit.geomID = p.hit.geomID[i];
    rh.hit.instID[0] = p.hit.instID[0][i];
}

// Pixel-centre rays of a tile, shaded (interactive) or for depth and identity only.
void centres_packets(const Tracer& tracer, const CameraFrame& frame, const TileRange& t, bool shade,
                     Framebuffer& out) {
    for (int by = t.y0; by < t.y1; by += kBlock) {
        for (int bx = t.x0; bx < t.x1; bx += kBlock) {
            alignas(64) int valid[kPacket];
            RTCRayHit16 packet;
            for (int k = 0; k < kPacket; ++k) {
                const int x = bx + k % kBlock;
                const int y = by + k / kBlock;
                const bool inside = x < t.x1 && y < t.y1;
                valid[k] = inside ? -1 : 0;
                // Lanes past the image edge get a harmless ray; Embree skips them anyway.
                const Ray ray = centre_ray(frame, out, inside ? x : t.x0, inside ? y : t.y0);
                const auto i = static_cast<std::size_t>(k);
                packet.ray.org_x[i] = ray.origin.x;
                packet.ray.org_y[i] = ray.origin.y;
                packet.ray.org_z[i] = ray.origin.z;
                packet.ray.tnear[i] = 0.0f;
                packet.ray.dir_x[i] = ray.direction.x;
                packet.ray.dir_y[i] = ray.direction.y;
                packet.ray.dir_z[i] = ray.direction.z;
                packet.ray.time[i] = 0.0f;
                packet.ray.tfar[i] = std::numeric_limits<float>::infinity();
                packet.ray.mask[i] = ~0u;
                packet.ray.id[i] = 0;
                packet.ray.flags[i] = 0;
                packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
                packet.hit.primID[i] = RTC_INVALID_GEOMETRY_ID;
                packet.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
            }
            embree::RayContext context(RTC_INTERSECT_CONTEXT_FLAG_COHERENT);
            rtcIntersect16(valid, tracer.scene().handle(), &context.embree, &packet);
            for (int k = 0; k < kPacket; ++k) {
                if (valid[k] == 0) {
                    continue;
                }
                RTCRayHit rh;
                unpack(packet, k, rh);
                store(out, bx + k % kBlock, by + k / kBlock, tracer.finish(rh, shade, nullptr));
            }
        }
    }
}

void centres_single(const Tracer& tracer, const CameraFrame& frame, const TileRange& t, bool shade,
                    Framebuffer& out) {
    for (int y = t.y0; y < t.y1; ++y) {
        for (int x = t.x0; x < t.x1; ++x) {
            RTCRayHit rh;
            Tracer::start(rh, centre_ray(frame, out, x, y));
            tracer.intersect(rh);
            store(out, x, y, tracer.finish(rh, shade, nullptr));
        }
    }
}

void centres(PrimaryRays rays, const Tracer& tracer, const CameraFrame& frame, const TileRange& t,
             bool shade, Framebuffer& out) {
    if (rays == PrimaryRays::packets) {
        centres_packets(tracer, frame, t, shade, out);
    } else {
        centres_single(tracer, frame, t, shade, out);
    }
}

// Colour and alpha from jittered samples; depth and identity stay those of the centre ray,
// traced as an interactive render traces it, so the ID buffer is the interactive one exactly.
void reference(PrimaryRays rays, const Tracer& tracer, const CameraFrame& frame,
               const RenderSettings& settings, const TileRange& t, Framebuffer& out) {
    centres(rays, tracer, frame, t, false, out);
    const int samples = settings.samples_per_pixel;
    const float weight = 1.0f / static_cast<float>(samples);
    for (int y = t.y0; y < t.y1; ++y) {
        for (int x = t.x0; x < t.x1; ++x) {
            glm::vec3 rgb(0.0f);
            float alpha = 0.0f;
            const std::size_t index = out.index(x, y);
            for (int s = 0; s < samples; ++s) {
                embree::SampleRng rng(settings.seed, index, static_cast<std::uint64_t>(s));
                const glm::vec2 at = embree::pixel_sample(s, samples, rng);
                RTCRayHit rh;
                Tracer::start(
                    rh, primary_ray(frame, out.width, out.height, static_cast<float>(x) + at.x,
                                    static_cast<float>(y) + at.y));
                tracer.intersect(rh);
                const RayResult r = tracer.finish(rh, true, &rng);
                rgb += r.rgb;
                alpha += r.alpha;
            }
            out.rgba[4 * index + 0] = rgb.r * weight;
            out.rgba[4 * index + 1] = rgb.g * weight;
            out.rgba[4 * index + 2] = rgb.b * weight;
            out.rgba[4 * index + 3] = alpha * weight;
        }
    }
}

PrimaryRays primary_rays(const std::string& mode) {
    if (mode.empty() || mode == "packets") {
        return PrimaryRays::packets;
    }
    if (mode == "single") {
        return PrimaryRays::single;
    }
    throw ValueError(
        fmt::format("unknown embree mode '{}'; valid: packets (the default), single", mode));
}

void check_settings(const RenderSettings& s) {
    if (s.samples_per_pixel < 1) {
        throw ValueError(
            fmt::format("samples_per_pixel {} must be at least 1", s.samples_per_pixel));
    }
    if (s.ao_samples < 0) {
        throw ValueError(fmt::format("ao_samples {} must not be negative", s.ao_samples));
    }
    if (!(s.ao_distance >= 0.0f) || !std::isfinite(s.ao_distance)) {
        throw ValueError(
            fmt::format("ao_distance {} must be finite and not negative", s.ao_distance));
    }
}

}  // namespace

EmbreeRenderer::EmbreeRenderer() : impl_(std::make_unique<Impl>()) {}
EmbreeRenderer::~EmbreeRenderer() = default;

Capabilities EmbreeRenderer::capabilities() const {
    Capabilities c;
    c.exact_spheres = true;
    c.transparency = true;
    c.shadows = true;
    c.ambient_occlusion = true;
    c.id_buffer = true;
    return c;
}

void EmbreeRenderer::set_scene(const Scene& scene) {
    scene.validate();
    impl_->scene.reset();  // free the old hierarchy before building the new one
    impl_->memory.restart_peak();
    const auto start = std::chrono::steady_clock::now();
    impl_->scene = std::make_unique<embree::EmbreeScene>(impl_->device, scene);
    impl_->build_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    impl_->diagonal = scene.bounds().diagonal();
}

EmbreeStats EmbreeRenderer::stats() const {
    EmbreeStats s;
    s.embree_bytes = bytes_of(impl_->memory.current);
    s.embree_peak_bytes = bytes_of(impl_->memory.peak);
    s.build_seconds = impl_->build_seconds;
    return s;
}

void EmbreeRenderer::render(const Camera& camera, const RenderSettings& settings,
                            Framebuffer& out) {
    if (!impl_->scene) {
        throw Error("embree: render() called before set_scene()");
    }
    const CameraFrame frame = camera_frame(camera, settings.width, settings.height);
    check_settings(settings);
    const PrimaryRays rays = primary_rays(settings.mode);
    out.resize(settings.width, settings.height);
    out.scene_diagonal = impl_->diagonal;
    const Tracer tracer(*impl_->scene, frame, settings, impl_->diagonal);
    const int tiles_x = (out.width + kTile - 1) / kTile;
    const int tiles_y = (out.height + kTile - 1) / kTile;
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y), [&](const auto& range) {
        for (int tile = range.begin(); tile != range.end(); ++tile) {
            const int x0 = (tile % tiles_x) * kTile;
            const int y0 = (tile / tiles_x) * kTile;
            const TileRange t{x0, y0, std::min(x0 + kTile, out.width),
                              std::min(y0 + kTile, out.height)};
            if (settings.quality == Quality::reference) {
                reference(rays, tracer, frame, settings, t, out);
            } else {
                centres(rays, tracer, frame, t, true, out);
            }
        }
    });
}

}  // namespace granary::render
