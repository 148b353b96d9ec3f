#pragma once
// What every backend renders into: linear colour, eye depth and the identity of the first opaque
// hit per pixel. Row 0 is the top row of the image; pixel (x, y) is at index y * width + x.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace granary::render {

/// `Framebuffer::object` of a pixel where no opaque geometry was hit.
inline constexpr std::uint32_t kNoObject = 0;

struct Framebuffer {
    int width = 0;
    int height = 0;
    /// Linear RGB (not premultiplied) with the background composited in, then alpha: the
    /// accumulated opacity of the geometry along the pixel's ray(s), 0 where only background.
    std::vector<float> rgba;
    /// Distance along the camera's view axis to the first opaque hit; +infinity where none.
    std::vector<float> depth;
    /// Which scene element the first opaque hit belongs to (Scene::object_of_particles,
    /// object_of_mesh, object_of_tubes: particle batches first, then meshes, then tube sets),
    /// or kNoObject.
    std::vector<std::uint32_t> object;
    /// The hit primitive within that element: the particle's ID for a particle batch, the
    /// triangle's index for a mesh, the line's index for a tube set; 0 where object is kNoObject.
    std::vector<std::uint64_t> id;
    /// Diagonal of the rendered scene's bounds: the "scene size" depth errors are relative to
    /// (kept in EXR files as the attribute granary:sceneDiagonal; 0 when unknown).
    float scene_diagonal = 0.0f;

    Framebuffer() = default;
    Framebuffer(int w, int h) { resize(w, h); }

    /// Sets the size and clears every pixel to background (colour 0, depth +inf, no object).
    void resize(int w, int h) {
        width = w;
        height = h;
        const auto n = pixel_count();
        rgba.assign(n * 4, 0.0f);
        depth.assign(n, std::numeric_limits<float>::infinity());
        object.assign(n, kNoObject);
        id.assign(n, 0);
    }
    [[nodiscard]] std::size_t pixel_count() const {
        return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    }
    [[nodiscard]] std::size_t index(int x, int y) const {
        return static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
               static_cast<std::size_t>(x);
    }
    [[nodiscard]] bool covered(std::size_t pixel) const { return object[pixel] != kNoObject; }
};

}  // namespace granary::render
