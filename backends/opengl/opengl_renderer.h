#pragma once
// The OpenGL backend: sphere impostors on the GPU through a headless EGL context, in three
// modes (RenderSettings::mode): "sprite" (a point sprite with the shading from a texture),
// "flat" (exact coverage and shading, the depth of the sphere's front), "exact" (ray–sphere
// per fragment with its true depth, so spheres cut each other and meshes correctly; the
// default). Meshes and tubes, translucent particles and meshes sorted back to front every
// frame, and an ID pass into the common framebuffer (backends/README.md).

#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "backends/renderer.h"

namespace granary::render {

struct OpenGLStats {
    std::string context;  ///< which EGL platform and GL renderer
    std::size_t particles = 0;
    std::size_t particle_gpu_bytes = 0;  ///< the particle buffers (not the framebuffer)
    std::size_t gpu_bytes = 0;           ///< every buffer the scene uses
    double upload_seconds = 0.0;         ///< the last set_scene
    double sort_seconds = 0.0;           ///< the last render's transparency sort (CPU)
};

class OpenGLRenderer final : public Renderer {
  public:
    /// Makes the EGL context; throws NoOpenGLContextError (no_context_error.h) when no OpenGL
    /// 4.5 context can be had, another granary::Error when the backend fails on one that can.
    /// Particle batches go to the GPU in chunks of `chunk_particles` (default 4 Mi: 64 MiB
    /// buffers), so that no buffer grows with the run.
    explicit OpenGLRenderer(std::size_t chunk_particles = std::size_t{1} << 22);
    ~OpenGLRenderer() override;
    OpenGLRenderer(const OpenGLRenderer&) = delete;
    OpenGLRenderer& operator=(const OpenGLRenderer&) = delete;

    [[nodiscard]] std::string_view name() const override { return "opengl"; }
    [[nodiscard]] Capabilities capabilities() const override;
    void set_scene(const Scene& scene) override;
    /// Quality::reference is refused (ValueError): shadows and occlusion are Embree's.
    void render(const Camera& camera, const RenderSettings& settings, Framebuffer& out) override;
    /// Draws a frame and waits for the GPU to finish it, without reading it back: for
    /// measuring frames per second.
    void draw(const Camera& camera, const RenderSettings& settings);
    [[nodiscard]] OpenGLStats stats() const;
    /// Profiling makes each frame wait for the GPU after each pass (slower) so that
    /// last_frame_passes() can say where the time went.
    void set_profiling(bool on);
    /// Milliseconds of the last profiled frame's passes, in order (empty if not profiled).
    [[nodiscard]] std::vector<std::pair<std::string, double>> last_frame_passes() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace granary::render
