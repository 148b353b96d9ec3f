#pragma once
// The interface every backend implements: a ray tracer (embree/) and a rasteriser (opengl/)
// alike. A backend takes a scene once (it may build acceleration structures or upload buffers)
// and renders it from any camera into a Framebuffer.

#include "scene/framebuffer.h"
#include "scene/scene.h"

#include <cstdint>
#include <string>
#include <string_view>

namespace granary::render {

enum class Quality {
    /// One sample per pixel at its centre, no shadows or occlusion: what the GPU draws.
    interactive,
    /// Several jittered samples per pixel (fixed seed), key-light shadows, ambient occlusion.
    reference,
};

struct RenderSettings {
    int width = 1280;
    int height = 720;
    Quality quality = Quality::interactive;
    /// Reference quality: samples per pixel (a square number is used as a stratified grid).
    int samples_per_pixel = 16;
    /// Reference quality: ambient-occlusion rays per sample and their length as a fraction of
    /// the scene's diagonal.
    int ao_samples = 4;
    float ao_distance = 0.05f;
    std::uint64_t seed = 1;
    /// Backend-specific mode (opengl: sprite, flat, exact); empty = the backend's default.
    std::string mode;
};

struct Capabilities {
    bool exact_spheres = false;
    bool transparency = false;
    bool shadows = false;
    bool ambient_occlusion = false;
    bool id_buffer = false;
};

class Renderer {
  public:
    virtual ~Renderer() = default;
    [[nodiscard]] virtual std::string_view name() const = 0;
    [[nodiscard]] virtual Capabilities capabilities() const = 0;
    /// Takes the scene's geometry. The scene must outlive the renderer's use of it: backends
    /// may share its arrays instead of copying them. Throws ValueError on an invalid scene.
    virtual void set_scene(const Scene& scene) = 0;
    /// Renders the scene given to set_scene from `camera` (used as given: callers fit it).
    virtual void render(const Camera& camera, const RenderSettings& settings, Framebuffer& out) = 0;
};

}  // namespace granary::render
