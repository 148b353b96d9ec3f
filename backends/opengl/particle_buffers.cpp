#include "backends/opengl/particle_buffers.h"

#include <tbb/parallel_for.h>
#include <glm/gtc/packing.hpp>

#include <algorithm>
#include <cstring>

#include "backends/shading.h"
#include "core/morton_order.h"

namespace granary::render::gl {

std::uint32_t pack_radius_and_t(float radius, float scale, float t) {
    const std::uint32_t r = glm::packHalf1x16(radius / scale);
    const std::uint32_t q = glm::packUnorm1x16(std::clamp(t, 0.0f, 1.0f));
    return r | (q << 16);
}

GpuParticleBatch upload_particles(const ParticleBatch& batch, std::size_t chunk_particles) {
    GpuParticleBatch out;
    const std::size_t n = batch.size();
    const auto& coloring = batch.coloring;
    out.color_mode = !coloring.colors.empty() ? 1 : !coloring.scalar.empty() ? 0 : 2;
    out.color = coloring.color;
    float largest = 0.0f;
    for (const auto& s : batch.spheres) {
        largest = std::max(largest, s.w);
    }
    out.radius_scale = largest > 0.0f ? largest : 1.0f;
    static_assert(sizeof(glm::vec4) == 4 * sizeof(float));
    out.source =
        morton_order(std::span(reinterpret_cast<const float*>(batch.spheres.data()), 4 * n), 4);
    const auto& source = out.source;
    out.opacity_mode = batch.opacity.scalar.empty() ? 0 : 1;
    out.opacity = batch.opacity.opacity;
    if (out.opacity_mode == 1) {
        out.item_opacity.resize(n);
        tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
            out.item_opacity[i] = shading::item_opacity(batch.opacity, source[i]);
        });
        for (const float a : out.item_opacity) {
            out.has_opaque = out.has_opaque || shading::is_opaque(a);
            out.has_translucent = out.has_translucent || (a > 0.0f && a < 1.0f);
        }
    } else {
        out.has_opaque = shading::is_opaque(out.opacity);
        out.has_translucent = out.opacity > 0.0f && out.opacity < 1.0f;
    }
    const auto& mapping = coloring.mapping;
    for (std::size_t first = 0; first < n; first += chunk_particles) {
        ParticleChunk chunk;
        chunk.first = first;
        chunk.count = std::min(chunk_particles, n - first);
        std::vector<std::uint32_t> packed(4 * chunk.count);
        tbb::parallel_for(std::size_t{0}, chunk.count, [&](std::size_t k) {
            const std::size_t i = source[first + k];
            const glm::vec4& s = batch.spheres[i];
            const float t = out.color_mode == 0
                                ? shading::ramp(coloring.scalar[i], mapping.lo, mapping.hi)
                                : 0.0f;
            std::memcpy(&packed[4 * k], &s, 3 * sizeof(float));
            packed[4 * k + 3] = pack_radius_and_t(s.w, out.radius_scale, t);
        });
        chunk.packed = make_buffer(packed.size() * sizeof(std::uint32_t), packed.data());
        chunk.packed_texels =
            buffer_texture(chunk.packed, GL_RGBA32UI, chunk.count, "a chunk of particles");
        out.gpu_bytes += packed.size() * sizeof(std::uint32_t);
        GLuint vao = 0;
        glCreateVertexArrays(1, &vao);
        chunk.vertex_array = VertexArray(vao);
        glVertexArrayVertexBuffer(vao, 0, chunk.packed.get(), 0, 16);
        glEnableVertexArrayAttrib(vao, 0);
        glVertexArrayAttribFormat(vao, 0, 3, GL_FLOAT, GL_FALSE, 0);
        glVertexArrayAttribBinding(vao, 0, 0);
        glEnableVertexArrayAttrib(vao, 1);
        glVertexArrayAttribIFormat(vao, 1, 1, GL_UNSIGNED_INT, 12);
        glVertexArrayAttribBinding(vao, 1, 0);
        if (out.color_mode == 1) {
            std::vector<glm::vec3> colors(chunk.count);
            tbb::parallel_for(std::size_t{0}, chunk.count, [&](std::size_t k) {
                colors[k] = coloring.colors[source[first + k]];
            });
            chunk.colors = make_buffer(chunk.count * sizeof(glm::vec3), colors.data());
            out.gpu_bytes += chunk.count * sizeof(glm::vec3);
            glVertexArrayVertexBuffer(vao, 1, chunk.colors.get(), 0, sizeof(glm::vec3));
            glEnableVertexArrayAttrib(vao, 2);
            glVertexArrayAttribFormat(vao, 2, 3, GL_FLOAT, GL_FALSE, 0);
            glVertexArrayAttribBinding(vao, 2, 1);
        }
        if (out.opacity_mode == 1) {
            chunk.opacity = make_buffer(chunk.count * sizeof(float), &out.item_opacity[first]);
            out.gpu_bytes += chunk.count * sizeof(float);
            glVertexArrayVertexBuffer(vao, 2, chunk.opacity.get(), 0, sizeof(float));
            glEnableVertexArrayAttrib(vao, 3);
            glVertexArrayAttribFormat(vao, 3, 1, GL_FLOAT, GL_FALSE, 0);
            glVertexArrayAttribBinding(vao, 3, 2);
        }
        check_gl("uploading particles");
        out.chunks.push_back(std::move(chunk));
    }
    return out;
}

}  // namespace granary::render::gl
