#pragma once
// Particle batches on the GPU, in chunks of at most a few million particles so that no single
// buffer grows with the run: 16 bytes a particle (x y z float32, radius as a float16 fraction of
// the batch's largest radius, colour map t as unorm16), plus per-item colours (12 bytes) or
// opacities (4 bytes) only for batches that have them. The particles go up in Morton order
// (core/morton_order.h); `source` maps a GPU index back to the batch's.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "backends/opengl/gl_program.h"
#include "scene/scene.h"

namespace granary::render::gl {

/// Particles per chunk: 4 Mi × 16 bytes = 64 MiB buffers.
inline constexpr std::size_t kChunkParticles = std::size_t{1} << 22;

struct ParticleChunk {
    std::size_t first = 0;  ///< GPU index of its first particle
    std::size_t count = 0;
    Buffer packed;
    Texture packed_texels;  ///< `packed` as a buffer texture (particle.glsl's u_particles)
    Buffer colors;          ///< only with per-item colours
    Buffer opacity;         ///< only with per-item opacity
    VertexArray vertex_array;
};

struct GpuParticleBatch {
    std::vector<ParticleChunk> chunks;
    int color_mode = 0;  ///< 0: scalar through the map, 1: per-item colour, 2: one colour
    glm::vec3 color{0.8f};
    float radius_scale = 1.0f;
    int opacity_mode = 0;  ///< 0: one opacity, 1: per item
    float opacity = 1.0f;
    /// The batch index of each GPU index (IDs and sorting need it on the CPU).
    std::vector<std::uint32_t> source;
    /// Per-item opacity as uploaded, by GPU index (sorting needs it on the CPU); empty with one
    /// opacity.
    std::vector<float> item_opacity;
    bool has_opaque = false;
    bool has_translucent = false;
    std::size_t gpu_bytes = 0;
};

/// Packs and uploads `batch` (validated) with `map` its colour map (null without a scalar).
GpuParticleBatch upload_particles(const ParticleBatch& batch, std::size_t chunk_particles);

/// The packed word of a particle: radius / scale as float16 (low half), t as unorm16 (high).
std::uint32_t pack_radius_and_t(float radius, float scale, float t);

}  // namespace granary::render::gl
