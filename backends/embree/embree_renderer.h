#pragma once
// The Embree backend: a CPU ray tracer that draws spheres, meshes and tubes exactly, with
// transparency, and at reference quality adds antialiasing, key-light shadows and ambient
// occlusion (backends/README.md). Embree's headers stay inside the library.

#include "backends/renderer.h"

#include <cstddef>
#include <memory>
#include <string_view>

namespace granary::render {

/// What the last set_scene cost, from Embree's memory monitor (bench/render_bench.cpp).
struct EmbreeStats {
    /// Bytes Embree holds now: its hierarchy and the buffers it copied (meshes, tubes), not the
    /// scene's arrays it shares (spheres).
    std::size_t embree_bytes = 0;
    /// The most Embree held at once since the last set_scene began (build temporaries included).
    std::size_t embree_peak_bytes = 0;
    /// Seconds the last set_scene spent creating Embree's geometries and building the hierarchy
    /// (without validating the scene).
    double build_seconds = 0.0;
};

class EmbreeRenderer final : public Renderer {
  public:
    /// Creates the Embree device; throws granary::Error if Embree cannot start.
    EmbreeRenderer();
    ~EmbreeRenderer() override;
    EmbreeRenderer(const EmbreeRenderer&) = delete;
    EmbreeRenderer& operator=(const EmbreeRenderer&) = delete;

    [[nodiscard]] std::string_view name() const override { return "embree"; }
    [[nodiscard]] Capabilities capabilities() const override;
    void set_scene(const Scene& scene) override;
    /// RenderSettings::mode picks how interactive primary rays are traced: "packets" (16-ray
    /// packets, the default) or "single" (one rtcIntersect1 per ray). Both give the same image.
    void render(const Camera& camera, const RenderSettings& settings, Framebuffer& out) override;
    [[nodiscard]] EmbreeStats stats() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace granary::render
