// The frame: opaque meshes, tubes and spheres with depth testing, then every translucent sphere
// and triangle in one back-to-front order with `over` blending, then the attachments read back
// into the common framebuffer (rows flipped: OpenGL's row 0 is the bottom).

#include "backends/opengl/opengl_renderer.h"

#include <epoxy/gl.h>
#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <glm/vec2.hpp>
#include <limits>
#include <map>

#include "backends/opengl/egl_context.h"
#include "backends/opengl/gl_program.h"
#include "backends/opengl/particle_buffers.h"
#include "backends/shading.h"
#include "core/error.h"
#include "scene/colormap.h"

namespace granary::render {

using gl::Buffer;
using gl::Program;

namespace {

constexpr std::array<std::string_view, 3> kModes = {"sprite", "flat", "exact"};
constexpr int kSpriteSize = 64;
// The compute rasteriser takes spheres whose bounds cover at most this many pixels (one
// invocation walks them all); larger ones are drawn as quads.
constexpr float kLargestComputeArea = 4096.0f;
constexpr int kTile = 8;                   // tiles.glsl's
constexpr std::size_t kDepthBuckets = 32;  // tiles.glsl's kBuckets
// Colour map tables on the GPU: the linear colour of each value of a unorm16 t.
constexpr std::size_t kColorMapEntries = 65536;

// std140 layout of `Frame` in common.glsl.
struct FrameBlock {
    glm::vec4 eye, forward, right, up, extent, depth_range, key_dir, head_dir, lights, lights2;
};

struct GpuMesh {
    Buffer vertices;
    Buffer elements;
    Buffer triangle_data;   // normal, colour per triangle
    Buffer vertex_scalars;  // per vertex, when the mesh has them (attribute 1)
    gl::VertexArray vertex_array;
    // Per-vertex scalar colouring: interpolated by the rasteriser, mapped per fragment.
    bool vertex_scalar = false;
    std::string colormap;
    float lo = 0.0f, hi = 1.0f;
    std::size_t triangles = 0;
    float opacity = 1.0f;
    std::vector<glm::vec3> centroids;  // for sorting when translucent
    std::vector<glm::uvec3> indices;
    std::size_t gpu_bytes = 0;
};

struct GpuTubes {
    Buffer segments;
    std::size_t count = 0;
    int color_mode = 2;
    glm::vec3 color{0.8f};
    std::string colormap;
    float lo = 0.0f, hi = 1.0f;
};

// One translucent item in the sorted list: a particle of a chunk or a triangle of a mesh.
struct SortedItem {
    float key;            // distance from the eye: larger first
    std::uint32_t owner;  // batch × 2^16 + chunk for particles; 2^31 + mesh for triangles
    std::uint32_t local;  // the particle within its chunk, or the triangle
};
constexpr std::uint32_t kMeshOwner = 1u << 31;

void uniform(GLuint p, const char* name, int v) {
    glProgramUniform1i(p, glGetUniformLocation(p, name), v);
}
void uniform(GLuint p, const char* name, unsigned v) {
    glProgramUniform1ui(p, glGetUniformLocation(p, name), v);
}
void uniform(GLuint p, const char* name, float v) {
    glProgramUniform1f(p, glGetUniformLocation(p, name), v);
}
void uniform(GLuint p, const char* name, const glm::vec3& v) {
    glProgramUniform3f(p, glGetUniformLocation(p, name), v.x, v.y, v.z);
}
void uniform(GLuint p, const char* name, const glm::vec2& v) {
    glProgramUniform2f(p, glGetUniformLocation(p, name), v.x, v.y);
}

std::string mode_define(std::string_view mode) {
    return mode == "sprite" ? "#define MODE_SPRITE 1\n"
           : mode == "flat" ? "#define MODE_FLAT 1\n"
                            : "#define MODE_EXACT 1\n";
}

// Whether the compute shading gives a SIMD lane a tile: forced by GRANARY_OPENGL_LANES, else on
// Mesa's software rasterisers (GL_RENDERER "llvmpipe (...)", "softpipe").
bool lanes_are_tiles(const std::string& renderer) {
    if (const char* forced = std::getenv("GRANARY_OPENGL_LANES")) {
        return std::string_view(forced) == "tiles";
    }
    for (const char* name : {"llvmpipe", "softpipe", "swrast", "SWR"}) {
        if (renderer.find(name) != std::string::npos) {
            return true;
        }
    }
    return false;
}

}  // namespace

struct OpenGLRenderer::Impl {
    gl::EglContext context;
    std::size_t chunk_particles = gl::kChunkParticles;
    const Scene* scene = nullptr;
    std::vector<gl::GpuParticleBatch> batches;
    std::vector<GpuMesh> meshes;
    std::vector<GpuTubes> tubes;
    struct ColorMapTable {
        Buffer entries;
        gl::Texture texels;
    };
    std::map<std::string, ColorMapTable> colormaps;
    std::map<std::string, int> colormap_entries;
    Bounds bounds;
    // Whether anything is drawn translucent: it blends over the background, so the colour
    // target is cleared; without it only depth is, and read_back puts the background wherever
    // the eye depth stayed infinite.
    bool has_translucency = false;
    double upload_seconds = 0.0;
    double sort_seconds = 0.0;

    // Programs by mode: points, quads; and the shared ones.
    std::map<std::string, Program> point_programs, quad_programs, tile_shade_programs;
    Program classify_program, mesh_program, tube_program, tile_count_program, tile_sum_program,
        tile_scan_program, tile_fill_program, depth_program;

    Buffer frame_block = gl::make_buffer(sizeof(FrameBlock), nullptr, GL_DYNAMIC_STORAGE_BIT);
    Buffer dummy = gl::make_buffer(16, nullptr);
    Buffer large_list;  // classify.comp's output, one chunk at a time
    std::size_t large_capacity = 0;
    Buffer command = gl::make_buffer(4 * sizeof(std::uint32_t), nullptr, GL_DYNAMIC_STORAGE_BIT);
    Buffer order, sorted_elements;
    std::size_t order_capacity = 0;
    gl::Texture sprite;

    // With profiling on, the frame waits for the GPU at the passes' boundaries and notes the
    // time (GPU timestamp queries are not reliable on llvmpipe, which runs commands at flushes).
    enum Mark {
        kBegin,
        kStart,
        kRasterised,
        kChunk,  // the last chunk's compute passes begin
        kCounted,
        kScanned,
        kBinned,
        kTilesShaded,
        kTranslucent,
        kMarks
    };
    bool profiling = false;
    std::array<std::chrono::steady_clock::time_point, kMarks> marks{};
    std::array<bool, kMarks> marked{};
    void mark(Mark m) {
        if (profiling) {
            glFinish();
            marks[m] = std::chrono::steady_clock::now();
            marked[m] = true;
        }
    }

    gl::Framebuffer fbo;
    gl::Texture color_target, depth_target, id_target, depth_buffer;
    // The compute rasteriser's tiles: counts per tile and depth bucket, the buckets' list offsets
    // within their tile, each tile's list offset (and the total), the lists.
    Buffer tile_counts, tile_counts_large, tile_offsets, tile_bases, tile_buckets, tile_list;
    // The same as buffer textures for the passes that read them (tiles.glsl).
    gl::Texture tile_count_texels, tile_count_large_texels, tile_offset_texels, tile_base_texels,
        tile_bucket_texels, tile_list_texels, sphere_bin_texels, sphere_slot_texels;
    // Per sphere of a chunk: how it was binned, and a small one's slots (tiles.glsl).
    Buffer sphere_bins, sphere_slots;
    std::size_t sphere_bin_capacity = 0;
    std::size_t tile_capacity = 0;
    int tiles_x = 0, tiles_y = 0;
    int width = 0, height = 0;

    Impl() {
        glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
        glEnable(GL_PROGRAM_POINT_SIZE);
        // Points are squares whose centre pixel is the point's (no smoothing, no sprite origin
        // games): gl_PointCoord is not used, the fragment shader works from gl_FragCoord.
        GLuint t = 0;
        glCreateTextures(GL_TEXTURE_2D, 1, &t);
        sprite = gl::Texture(t);
        glTextureStorage2D(t, 1, GL_RG32F, kSpriteSize, kSpriteSize);
        glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTextureParameteri(t, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTextureParameteri(t, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        classify_program = gl::build_program(
            {{GL_COMPUTE_SHADER, {"common.glsl", "particle.glsl", "classify.comp"}}});
        mesh_program = gl::build_program({{GL_VERTEX_SHADER, {"common.glsl", "mesh.vert"}},
                                          {GL_FRAGMENT_SHADER, {"common.glsl", "mesh.frag"}}});
        tube_program = gl::build_program({{GL_VERTEX_SHADER, {"common.glsl", "tube.vert"}},
                                          {GL_FRAGMENT_SHADER, {"common.glsl", "tube.frag"}}});
        auto tiles = [](const char* file) {
            return gl::build_program(
                {{GL_COMPUTE_SHADER, {"common.glsl", "particle.glsl", "tiles.glsl", file}}});
        };
        tile_count_program = tiles("tile_count.comp");
        tile_sum_program = tiles("tile_sum.comp");
        tile_scan_program = tiles("tile_scan.comp");
        tile_fill_program = tiles("tile_fill.comp");
        depth_program =
            gl::build_program({{GL_VERTEX_SHADER, {"common.glsl", "fullscreen.vert"}},
                               {GL_FRAGMENT_SHADER, {"common.glsl", "depth_from_eye.frag"}}});
        gl::check_gl("building the shaders");
    }

    // The program of `stages` for `mode`, built on first use and kept in `cache`.
    static const Program& for_mode(std::map<std::string, Program>& cache, std::string_view mode,
                                   const std::vector<gl::Stage>& stages,
                                   const std::string& defines = "") {
        auto& p = cache[std::string(mode)];
        if (p.get() == 0) {
            p = gl::build_program(stages, mode_define(mode) + defines);
        }
        return p;
    }
    // A CPU rasteriser runs a work group's invocations as SIMD vectors on a few cores: the
    // compute shading then gives each lane a tile (tile_shade.comp). GRANARY_OPENGL_LANES=tiles
    // or pixels chooses either anywhere (the tests draw both on one device).
    const bool cpu_rasteriser = lanes_are_tiles(context.renderer());
    const Program& points_for(std::string_view mode) {
        return for_mode(point_programs, mode,
                        {{GL_VERTEX_SHADER, {"common.glsl", "particle.glsl", "sphere_points.vert"}},
                         {GL_FRAGMENT_SHADER, {"common.glsl", "particle.glsl", "sphere.frag"}}});
    }
    const Program& quads_for(std::string_view mode) {
        return for_mode(quad_programs, mode,
                        {{GL_VERTEX_SHADER, {"common.glsl", "particle.glsl", "sphere_quads.vert"}},
                         {GL_FRAGMENT_SHADER, {"common.glsl", "particle.glsl", "sphere.frag"}}});
    }
    const Program& tile_shade_for(std::string_view mode) {
        return for_mode(tile_shade_programs, mode,
                        {{GL_COMPUTE_SHADER,
                          {"common.glsl", "particle.glsl", "tiles.glsl", "tile_shade.comp"}}},
                        cpu_rasteriser ? "#define LANES_ARE_TILES 1\n" : "");
    }

    void bind_colormap(GLuint program, const std::string& name) {
        auto it = colormaps.find(name);
        if (it == colormaps.end()) {
            const auto& map = ColorMap::named(name);
            // Every value of the particles' 16-bit colour coordinate, decoded once here.
            std::vector<glm::vec4> entries(kColorMapEntries);
            tbb::parallel_for(std::size_t{0}, entries.size(), [&](std::size_t k) {
                entries[k] = glm::vec4(
                    map.sample_linear(static_cast<float>(k) / (kColorMapEntries - 1)), 0.0f);
            });
            Buffer table = gl::make_buffer(entries.size() * sizeof(glm::vec4), entries.data());
            gl::Texture texels =
                gl::buffer_texture(table, GL_RGBA32F, entries.size(), "a colour map");
            it = colormaps.emplace(name, ColorMapTable{std::move(table), std::move(texels)}).first;
            colormap_entries[name] = static_cast<int>(entries.size());
        }
        glBindTextureUnit(3, it->second.texels.get());
        uniform(program, "u_colormap_entries", colormap_entries[name]);
    }

    // Per-vertex scalars through the mesh's colour map, or the triangles' colours.
    void mesh_color_uniforms(GLuint program, const GpuMesh& g) {
        uniform(program, "u_vertex_scalar", g.vertex_scalar ? 1 : 0);
        if (g.vertex_scalar) {
            uniform(program, "u_range", glm::vec2(g.lo, g.hi));
            bind_colormap(program, g.colormap);
        }
    }

    void resize_targets(int w, int h) {
        if (w == width && h == height && fbo.get() != 0) {
            return;
        }
        width = w;
        height = h;
        auto make = [&](GLenum format) {
            GLuint t = 0;
            glCreateTextures(GL_TEXTURE_2D, 1, &t);
            glTextureStorage2D(t, 1, format, w, h);
            return gl::Texture(t);
        };
        color_target = make(GL_RGBA32F);
        depth_target = make(GL_R32F);
        id_target = make(GL_RG32UI);  // object, index
        depth_buffer = make(GL_DEPTH_COMPONENT32F);
        tiles_x = (w + kTile - 1) / kTile;
        tiles_y = (h + kTile - 1) / kTile;
        const auto tiles = static_cast<std::size_t>(tiles_x) * static_cast<std::size_t>(tiles_y);
        tile_counts = gl::make_buffer(tiles * kDepthBuckets * sizeof(std::uint32_t), nullptr,
                                      GL_DYNAMIC_STORAGE_BIT);
        tile_counts_large = gl::make_buffer(tiles * kDepthBuckets * sizeof(std::uint32_t), nullptr,
                                            GL_DYNAMIC_STORAGE_BIT);
        tile_offsets = gl::make_buffer(tiles * kDepthBuckets * sizeof(std::uint32_t), nullptr);
        tile_bases = gl::make_buffer((tiles + 1) * sizeof(std::uint32_t), nullptr);
        tile_count_texels =
            gl::buffer_texture(tile_counts, GL_R32UI, tiles * kDepthBuckets, "the tiles' counts");
        tile_count_large_texels = gl::buffer_texture(tile_counts_large, GL_R32UI,
                                                     tiles * kDepthBuckets, "the tiles' counts");
        tile_offset_texels = gl::buffer_texture(tile_offsets, GL_R32UI, tiles * kDepthBuckets,
                                                "the tiles' bucket offsets");
        tile_base_texels =
            gl::buffer_texture(tile_bases, GL_R32UI, tiles + 1, "the tiles' list offsets");
        tile_buckets = gl::make_buffer(tiles * sizeof(std::uint32_t), nullptr);
        tile_bucket_texels =
            gl::buffer_texture(tile_buckets, GL_R32UI, tiles, "the tiles' filled buckets");
        GLuint f = 0;
        glCreateFramebuffers(1, &f);
        fbo = gl::Framebuffer(f);
        glNamedFramebufferTexture(f, GL_COLOR_ATTACHMENT0, color_target.get(), 0);
        glNamedFramebufferTexture(f, GL_COLOR_ATTACHMENT1, depth_target.get(), 0);
        glNamedFramebufferTexture(f, GL_COLOR_ATTACHMENT2, id_target.get(), 0);
        glNamedFramebufferTexture(f, GL_DEPTH_ATTACHMENT, depth_buffer.get(), 0);
        const GLenum draw[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
        glNamedFramebufferDrawBuffers(f, 3, draw);
        if (glCheckNamedFramebufferStatus(f, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            throw Error(fmt::format("the {}×{} OpenGL framebuffer is incomplete", w, h));
        }
        gl::check_gl("making the framebuffer");
    }

    void ensure_order_capacity(std::size_t n) {
        if (n <= order_capacity) {
            return;
        }
        order_capacity = std::max<std::size_t>(n, 2 * order_capacity);
        order = gl::make_buffer(order_capacity * sizeof(std::uint32_t), nullptr,
                                GL_DYNAMIC_STORAGE_BIT);
        sorted_elements = gl::make_buffer(order_capacity * 3 * sizeof(std::uint32_t), nullptr,
                                          GL_DYNAMIC_STORAGE_BIT);
    }

    // The pass-independent uniforms of a batch chunk's draw.
    void batch_uniforms(GLuint p, std::size_t b, const gl::GpuParticleBatch& g,
                        const gl::ParticleChunk& chunk, int pass) {
        uniform(p, "u_color", g.color);
        uniform(p, "u_color_mode", g.color_mode);
        uniform(p, "u_radius_scale", g.radius_scale);
        uniform(p, "u_opacity", g.opacity);
        uniform(p, "u_opacity_mode", g.opacity_mode);
        uniform(p, "u_pass", pass);
        uniform(p, "u_object", static_cast<unsigned>(scene->object_of_particles(b)));
        uniform(p, "u_index_base", static_cast<unsigned>(chunk.first));
        if (g.color_mode == 0) {
            bind_colormap(p, scene->particles[b].coloring.mapping.colormap);
        }
        glBindTextureUnit(4, chunk.packed_texels.get());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 2,
                         chunk.colors.get() != 0 ? chunk.colors.get() : dummy.get());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 3,
                         chunk.opacity.get() != 0 ? chunk.opacity.get() : dummy.get());
    }

    void update_sprite(const Lights& lights, const CameraFrame& frame) {
        const auto dirs = shading::light_directions(lights, frame);
        const glm::vec3 view = -frame.forward;
        std::vector<float> texels(2 * kSpriteSize * kSpriteSize);
        for (int j = 0; j < kSpriteSize; ++j) {
            for (int i = 0; i < kSpriteSize; ++i) {
                const float u = (static_cast<float>(i) + 0.5f) / kSpriteSize * 2.0f - 1.0f;
                const float v = (static_cast<float>(j) + 0.5f) / kSpriteSize * 2.0f - 1.0f;
                const float w = std::sqrt(std::max(0.0f, 1.0f - u * u - v * v));
                const glm::vec3 n =
                    glm::normalize(u * frame.right + v * frame.up + w * view + 1e-6f * view);
                const glm::vec3 dark = shading::shade(glm::vec3(0.0f), n, view, dirs, lights);
                const glm::vec3 lit = shading::shade(glm::vec3(1.0f), n, view, dirs, lights);
                const std::size_t at = 2 * static_cast<std::size_t>(j * kSpriteSize + i);
                texels[at] = lit.x - dark.x;
                texels[at + 1] = dark.x;
            }
        }
        glTextureSubImage2D(sprite.get(), 0, 0, 0, kSpriteSize, kSpriteSize, GL_RG, GL_FLOAT,
                            texels.data());
    }

    void frame_uniforms(const Camera& camera, int w, int h) {
        const CameraFrame f = camera_frame(camera, w, h);
        // The eye depths the scene spans: the near plane (perspective) and the far one.
        float d_min = std::numeric_limits<float>::max();
        float d_max = 0.0f;
        if (!bounds.empty()) {
            for (int k = 0; k < 8; ++k) {
                const glm::vec3 corner((k & 1) ? bounds.hi.x : bounds.lo.x,
                                       (k & 2) ? bounds.hi.y : bounds.lo.y,
                                       (k & 4) ? bounds.hi.z : bounds.lo.z);
                const float d = glm::dot(corner - f.eye, f.forward);
                d_min = std::min(d_min, d);
                d_max = std::max(d_max, d);
            }
        }
        const bool ortho = f.projection == Projection::orthographic;
        const float far_depth = std::max(d_max, 1e-6f) * 1.01f + 1e-6f;
        // Perspective: reversed depth near / d keeps precision at any distance, so the near
        // plane can sit very close; orthographic sees what lies in front of the eye plane.
        const float near_depth = ortho ? 0.0f : far_depth * 1e-7f;
        GLfloat largest_point[2] = {1.0f, 1.0f};
        glGetFloatv(GL_ALIASED_POINT_SIZE_RANGE, largest_point);
        const auto dirs = shading::light_directions(scene->lights, f);
        const auto& l = scene->lights;
        FrameBlock b{};
        b.eye = glm::vec4(f.eye, ortho ? 1.0f : 0.0f);
        b.forward = glm::vec4(f.forward, 0.0f);
        b.right = glm::vec4(f.right, 0.0f);
        b.up = glm::vec4(f.up, 0.0f);
        b.extent =
            glm::vec4(f.half_width, f.half_height, static_cast<float>(w), static_cast<float>(h));
        // The compute rasteriser's depth buckets slice [nearest scene depth, far].
        const float scene_near = bounds.empty() ? 0.0f : std::clamp(d_min, 0.0f, far_depth);
        b.depth_range = glm::vec4(near_depth, far_depth, largest_point[1], scene_near);
        b.key_dir = glm::vec4(dirs.key, 0.0f);
        b.head_dir = glm::vec4(dirs.headlight, 0.0f);
        b.lights = glm::vec4(l.ambient, l.headlight_intensity, l.key_intensity, l.specular);
        b.lights2 = glm::vec4(l.shininess, 0.0f, 0.0f, 0.0f);
        glNamedBufferSubData(frame_block.get(), 0, sizeof b, &b);
        glBindBufferBase(GL_UNIFORM_BUFFER, 0, frame_block.get());
        update_sprite(scene->lights, f);
    }

    // The compute rasteriser over every opaque sphere the quad path left, chunk by chunk, on top
    // of what is already drawn: bin the spheres into 8 × 8 tiles (count, scan, fill), then one
    // work group per tile finds each pixel's nearest sphere and shades it (tile_shade.comp).
    void rasterise_small_spheres(std::string_view mode) {
        const GLuint shade = tile_shade_for(mode).get();
        glMemoryBarrier(GL_FRAMEBUFFER_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
        glBindImageTexture(0, color_target.get(), 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA32F);
        glBindImageTexture(1, depth_target.get(), 0, GL_FALSE, 0, GL_READ_WRITE, GL_R32F);
        glBindImageTexture(2, id_target.get(), 0, GL_FALSE, 0, GL_READ_WRITE, GL_RG32UI);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 11, tile_counts.get());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 12, tile_offsets.get());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 14, tile_bases.get());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 15, tile_counts_large.get());
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 18, tile_buckets.get());
        if (sphere_bins.get() != 0) {
            glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 16, sphere_bins.get());
            glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 17, sphere_slots.get());
        }
        const auto tiles = static_cast<std::size_t>(tiles_x) * static_cast<std::size_t>(tiles_y);
        for (std::size_t b = 0; b < batches.size(); ++b) {
            const auto& g = batches[b];
            if (!g.has_opaque) {
                continue;
            }
            for (const auto& chunk : g.chunks) {
                const auto groups = static_cast<GLuint>((chunk.count + 255) / 256);
                const std::uint32_t zero = 0;
                for (const GLuint counts : {tile_counts.get(), tile_counts_large.get()}) {
                    glClearNamedBufferData(counts, GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT,
                                           &zero);
                }
                if (sphere_bin_capacity < chunk.count) {
                    sphere_bins = gl::make_buffer(chunk.count * sizeof(std::uint32_t), nullptr);
                    sphere_slots =
                        gl::make_buffer(chunk.count * 4 * sizeof(std::uint32_t), nullptr);
                    sphere_bin_texels =
                        gl::buffer_texture(sphere_bins, GL_R32UI, chunk.count, "the spheres' bins");
                    sphere_slot_texels = gl::buffer_texture(sphere_slots, GL_RGBA32UI, chunk.count,
                                                            "the spheres' slots");
                    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 16, sphere_bins.get());
                    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 17, sphere_slots.get());
                    sphere_bin_capacity = chunk.count;
                }
                for (const GLuint p : {tile_count_program.get(), tile_sum_program.get(),
                                       tile_scan_program.get(), tile_fill_program.get(), shade}) {
                    batch_uniforms(p, b, g, chunk, 0);
                    uniform(p, "u_count", static_cast<unsigned>(chunk.count));
                    uniform(p, "u_largest_area", kLargestComputeArea);
                }
                mark(kChunk);
                glUseProgram(tile_count_program.get());
                glDispatchCompute(groups, 1, 1);
                glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
                mark(kCounted);
                glUseProgram(tile_sum_program.get());
                const GLuint counts[2] = {tile_count_texels.get(), tile_count_large_texels.get()};
                glBindTextures(12, 2, counts);
                glDispatchCompute(static_cast<GLuint>((tiles + 255) / 256), 1, 1);
                glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
                glClearNamedBufferData(tile_counts_large.get(), GL_R32UI, GL_RED_INTEGER,
                                       GL_UNSIGNED_INT, &zero);
                glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
                glUseProgram(tile_scan_program.get());
                glDispatchCompute(1, 1, 1);
                glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT |
                                GL_BUFFER_UPDATE_BARRIER_BIT);
                // The lists' total decides their buffer: one small read back per chunk.
                std::uint32_t total = 0;
                glGetNamedBufferSubData(tile_bases.get(),
                                        static_cast<GLintptr>(tiles * sizeof(std::uint32_t)),
                                        sizeof total, &total);
                if (total > tile_capacity || tile_list.get() == 0) {
                    // Half again for the frames to come, within what a buffer texture can
                    // address (a total beyond it is refused by buffer_texture, by name).
                    GLint largest = 0;
                    glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &largest);
                    const std::size_t capacity = std::max<std::size_t>(
                        std::min<std::size_t>(total + total / 2, static_cast<std::size_t>(largest)),
                        std::max<std::size_t>(total, 1024));
                    Buffer list = gl::make_buffer(capacity * sizeof(std::uint32_t), nullptr);
                    // Throws before anything changes, so a later frame never uses a stale list.
                    gl::Texture texels =
                        gl::buffer_texture(list, GL_R32UI, capacity, "the tiles' sphere lists");
                    tile_list = std::move(list);
                    tile_list_texels = std::move(texels);
                    tile_capacity = capacity;
                }
                glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 13, tile_list.get());
                const GLuint texels[6] = {tile_list_texels.get(),   tile_base_texels.get(),
                                          tile_offset_texels.get(), sphere_bin_texels.get(),
                                          sphere_slot_texels.get(), tile_bucket_texels.get()};
                glBindTextures(5, 6, texels);  // tiles.glsl's units 5 to 10
                mark(kScanned);
                uniform(tile_fill_program.get(), "u_capacity",
                        static_cast<unsigned>(tile_capacity));
                glUseProgram(tile_fill_program.get());
                glDispatchCompute(groups, 1, 1);
                glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_TEXTURE_FETCH_BARRIER_BIT);
                mark(kBinned);
                glUseProgram(shade);
                if (cpu_rasteriser) {
                    glDispatchCompute(static_cast<GLuint>((tiles + 7) / 8), 1, 1);
                } else {
                    glDispatchCompute(static_cast<GLuint>(tiles_x), static_cast<GLuint>(tiles_y),
                                      1);
                }
                glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
            }
        }
        glMemoryBarrier(GL_FRAMEBUFFER_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT |
                        GL_TEXTURE_FETCH_BARRIER_BIT);
        mark(kTilesShaded);
        depth_from_spheres_pending = true;
    }
    bool depth_from_spheres_pending = false;

    // The depth buffer where the compute rasteriser drew, before translucent geometry.
    void depth_from_spheres() {
        glUseProgram(depth_program.get());
        glBindImageTexture(1, depth_target.get(), 0, GL_FALSE, 0, GL_READ_ONLY, GL_R32F);
        glDepthFunc(GL_ALWAYS);
        glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        glBindVertexArray(dummy_vertex_array());
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        glDepthFunc(GL_GREATER);
        depth_from_spheres_pending = false;
    }

    void draw_opaque(std::string_view mode) {
        glDisable(GL_BLEND);
        glDepthMask(GL_TRUE);
        glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        // Meshes.
        glUseProgram(mesh_program.get());
        for (std::size_t m = 0; m < meshes.size(); ++m) {
            const auto& g = meshes[m];
            if (g.triangles == 0 || !shading::is_opaque(g.opacity)) {
                continue;
            }
            uniform(mesh_program.get(), "u_object",
                    static_cast<unsigned>(scene->object_of_mesh(m)));
            uniform(mesh_program.get(), "u_sorted", 0);
            mesh_color_uniforms(mesh_program.get(), g);
            glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, g.triangle_data.get());
            glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, dummy.get());
            glVertexArrayElementBuffer(g.vertex_array.get(), g.elements.get());
            glBindVertexArray(g.vertex_array.get());
            glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(3 * g.triangles), GL_UNSIGNED_INT,
                           nullptr);
        }
        // Tubes.
        glUseProgram(tube_program.get());
        glBindVertexArray(dummy_vertex_array());
        for (std::size_t t = 0; t < tubes.size(); ++t) {
            const auto& g = tubes[t];
            if (g.count == 0) {
                continue;
            }
            const GLuint p = tube_program.get();
            uniform(p, "u_object", static_cast<unsigned>(scene->object_of_tubes(t)));
            uniform(p, "u_color_mode", g.color_mode);
            uniform(p, "u_color", g.color);
            uniform(p, "u_range", glm::vec2(g.lo, g.hi));
            if (g.color_mode == 0) {
                bind_colormap(p, g.colormap);
            }
            glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 8, g.segments.get());
            glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(36 * g.count));
        }
        // Spheres. Sprite mode: point sprites, and quads for those a point cannot draw. Exact
        // and flat: quads for the large ones, the compute rasteriser for the rest.
        const bool compute = mode != "sprite";
        const GLuint points = points_for(mode).get();
        const GLuint quads = quads_for(mode).get();
        const GLuint classify = classify_program.get();
        glBindTextureUnit(0, sprite.get());
        for (std::size_t b = 0; b < batches.size(); ++b) {
            const auto& g = batches[b];
            if (!g.has_opaque) {
                continue;
            }
            for (const auto& chunk : g.chunks) {
                if (!compute) {
                    glUseProgram(points);
                    batch_uniforms(points, b, g, chunk, 0);
                    glBindVertexArray(chunk.vertex_array.get());
                    glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(chunk.count));
                }
                if (large_capacity < chunk.count) {
                    large_capacity = chunk.count;
                    large_list = gl::make_buffer(large_capacity * sizeof(std::uint32_t), nullptr);
                }
                const std::uint32_t reset[4] = {0, 1, 0, 0};
                glNamedBufferSubData(command.get(), 0, sizeof reset, reset);
                glUseProgram(classify);
                batch_uniforms(classify, b, g, chunk, 0);
                uniform(classify, "u_count", static_cast<unsigned>(chunk.count));
                uniform(classify, "u_compute", compute ? 1 : 0);
                uniform(classify, "u_largest_area", kLargestComputeArea);
                glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, large_list.get());
                glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 6, command.get());
                glDispatchCompute(static_cast<GLuint>((chunk.count + 63) / 64), 1, 1);
                glMemoryBarrier(GL_COMMAND_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
                glUseProgram(quads);
                batch_uniforms(quads, b, g, chunk, 0);
                uniform(quads, "u_order_first", 0u);
                glBindBuffer(GL_DRAW_INDIRECT_BUFFER, command.get());
                glBindVertexArray(dummy_vertex_array());
                glDrawArraysIndirect(GL_TRIANGLES, nullptr);
                glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
            }
        }
        mark(kRasterised);
        if (compute) {
            rasterise_small_spheres(mode);
        }
        gl::check_gl("drawing the opaque geometry");
    }

    GLuint dummy_vertex_array() {
        if (empty_vertex_array.get() == 0) {
            GLuint v = 0;
            glCreateVertexArrays(1, &v);
            empty_vertex_array = gl::VertexArray(v);
        }
        return empty_vertex_array.get();
    }
    gl::VertexArray empty_vertex_array;

    void draw_translucent(std::string_view mode, const CameraFrame& f) {
        const auto start = std::chrono::steady_clock::now();
        const bool ortho = f.projection == Projection::orthographic;
        auto key_of = [&](const glm::vec3& p) {
            return ortho ? glm::dot(p - f.eye, f.forward) : glm::length(p - f.eye);
        };
        std::vector<SortedItem> items;
        for (std::size_t b = 0; b < batches.size(); ++b) {
            const auto& g = batches[b];
            if (!g.has_translucent) {
                continue;
            }
            const auto& spheres = scene->particles[b].spheres;
            for (std::size_t c = 0; c < g.chunks.size(); ++c) {
                const auto& chunk = g.chunks[c];
                const std::size_t at = items.size();
                items.resize(at + chunk.count);
                tbb::parallel_for(std::size_t{0}, chunk.count, [&](std::size_t k) {
                    const std::size_t i = chunk.first + k;
                    const float a = g.opacity_mode == 1 ? g.item_opacity[i] : g.opacity;
                    items[at + k] = {
                        a > 0.0f && a < 1.0f ? key_of(glm::vec3(spheres[g.source[i]])) : -1.0f,
                        static_cast<std::uint32_t>((b << 16) | c), static_cast<std::uint32_t>(k)};
                });
            }
        }
        for (std::size_t m = 0; m < meshes.size(); ++m) {
            const auto& g = meshes[m];
            if (g.triangles == 0 || shading::is_opaque(g.opacity) || g.opacity <= 0.0f) {
                continue;
            }
            for (std::size_t t = 0; t < g.triangles; ++t) {
                items.push_back({key_of(g.centroids[t]), kMeshOwner | static_cast<std::uint32_t>(m),
                                 static_cast<std::uint32_t>(t)});
            }
        }
        // Items of opacity 0 or 1 drop out (key -1); the rest far to near.
        items.erase(std::remove_if(items.begin(), items.end(),
                                   [](const SortedItem& s) { return s.key < 0.0f; }),
                    items.end());
        tbb::parallel_sort(items.begin(), items.end(),
                           [](const SortedItem& a, const SortedItem& b) {
                               return a.key != b.key       ? a.key > b.key
                                      : a.owner != b.owner ? a.owner < b.owner
                                                           : a.local < b.local;
                           });
        sort_seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (items.empty()) {
            return;
        }
        if (depth_from_spheres_pending) {
            depth_from_spheres();
        }
        ensure_order_capacity(items.size());
        std::vector<std::uint32_t> locals(items.size());
        std::vector<std::uint32_t> elements(3 * items.size(), 0);
        tbb::parallel_for(std::size_t{0}, items.size(), [&](std::size_t k) {
            locals[k] = items[k].local;
            if ((items[k].owner & kMeshOwner) != 0) {
                const auto& tri = meshes[items[k].owner & ~kMeshOwner].indices[items[k].local];
                elements[3 * k] = tri.x;
                elements[3 * k + 1] = tri.y;
                elements[3 * k + 2] = tri.z;
            }
        });
        glNamedBufferSubData(order.get(), 0,
                             static_cast<GLsizeiptr>(locals.size() * sizeof(std::uint32_t)),
                             locals.data());
        glNamedBufferSubData(sorted_elements.get(), 0,
                             static_cast<GLsizeiptr>(elements.size() * sizeof(std::uint32_t)),
                             elements.data());

        glEnablei(GL_BLEND, 0);
        glBlendFuncSeparatei(0, GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE,
                             GL_ONE_MINUS_SRC_ALPHA);
        glDepthMask(GL_FALSE);
        glColorMaski(1, GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        glColorMaski(2, GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 4, order.get());
        const GLuint quads = quads_for(mode).get();
        glBindTextureUnit(0, sprite.get());
        // Runs of consecutive items of one chunk or one mesh, one draw each.
        for (std::size_t first = 0; first < items.size();) {
            std::size_t end = first + 1;
            while (end < items.size() && items[end].owner == items[first].owner) {
                ++end;
            }
            const auto owner = items[first].owner;
            const auto count = static_cast<GLsizei>(end - first);
            if ((owner & kMeshOwner) != 0) {
                const std::size_t m = owner & ~kMeshOwner;
                const auto& g = meshes[m];
                const GLuint p = mesh_program.get();
                glUseProgram(p);
                uniform(p, "u_object", static_cast<unsigned>(scene->object_of_mesh(m)));
                uniform(p, "u_sorted", 1);
                uniform(p, "u_order_first", static_cast<unsigned>(first));
                uniform(p, "u_mesh_opacity", g.opacity);
                mesh_color_uniforms(p, g);
                glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 7, g.triangle_data.get());
                glVertexArrayElementBuffer(g.vertex_array.get(), sorted_elements.get());
                glBindVertexArray(g.vertex_array.get());
                // OpenGL takes the offset into the bound index buffer as a pointer.
                const std::uintptr_t bytes = 3 * first * sizeof(std::uint32_t);
                const auto* offset = reinterpret_cast<const void*>(bytes);  // NOLINT(*-int-to-ptr)
                glDrawElements(GL_TRIANGLES, 3 * count, GL_UNSIGNED_INT, offset);
            } else {
                const std::size_t b = owner >> 16;
                const auto& g = batches[b];
                const auto& chunk = g.chunks[owner & 0xffffu];
                glUseProgram(quads);
                batch_uniforms(quads, b, g, chunk, 1);
                uniform(quads, "u_order_first", static_cast<unsigned>(first));
                glBindVertexArray(dummy_vertex_array());
                glDrawArrays(GL_TRIANGLES, 0, 6 * count);
            }
            first = end;
        }
        glDisablei(GL_BLEND, 0);
        glDepthMask(GL_TRUE);
        glColorMaski(1, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        glColorMaski(2, GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        gl::check_gl("drawing the translucent geometry");
    }

    void draw_frame(const Camera& camera, const RenderSettings& settings) {
        if (scene == nullptr) {
            throw ValueError("render() before set_scene(): the OpenGL backend has no scene");
        }
        if (settings.quality == Quality::reference) {
            throw ValueError(
                "the opengl backend draws interactive quality only; reference quality (shadows, "
                "ambient occlusion, antialiasing) is the embree backend's");
        }
        const std::string mode = settings.mode.empty() ? std::string("exact") : settings.mode;
        if (std::find(kModes.begin(), kModes.end(), mode) == kModes.end()) {
            throw ValueError(
                fmt::format("unknown opengl mode '{}'; valid: sprite, flat, exact", settings.mode));
        }
        if (settings.width <= 0 || settings.height <= 0) {
            throw ValueError(fmt::format("an image of {}×{} pixels cannot be drawn", settings.width,
                                         settings.height));
        }
        context.make_current();
        resize_targets(settings.width, settings.height);
        frame_uniforms(camera, settings.width, settings.height);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo.get());
        glViewport(0, 0, settings.width, settings.height);
        const auto& bg = scene->background;
        const GLfloat clear_color[4] = {bg.x, bg.y, bg.z, 0.0f};
        const GLfloat clear_depth[4] = {std::numeric_limits<float>::infinity(), 0, 0, 0};
        const GLuint clear_id[4] = {0, 0, 0, 0};
        const GLfloat clear_z = 0.0f;  // reversed depth: 0 is infinitely far
        marked.fill(false);
        mark(kBegin);
        if (has_translucency) {
            glClearNamedFramebufferfv(fbo.get(), GL_COLOR, 0, clear_color);
            glClearNamedFramebufferuiv(fbo.get(), GL_COLOR, 2, clear_id);
        }
        glClearNamedFramebufferfv(fbo.get(), GL_COLOR, 1, clear_depth);
        glClearNamedFramebufferfv(fbo.get(), GL_DEPTH, 0, &clear_z);
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_GREATER);
        glDisable(GL_CULL_FACE);
        depth_from_spheres_pending = false;
        mark(kStart);
        draw_opaque(mode);
        draw_translucent(mode, camera_frame(camera, settings.width, settings.height));
        mark(kTranslucent);
    }

    void read_back(Framebuffer& out) {
        const int w = width;
        const int h = height;
        out.resize(w, h);
        const auto n = out.pixel_count();
        std::vector<float> color(4 * n);
        std::vector<float> depth(n);
        std::vector<std::uint32_t> ids(2 * n);
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        glNamedFramebufferReadBuffer(fbo.get(), GL_COLOR_ATTACHMENT0);
        glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, color.data());
        glNamedFramebufferReadBuffer(fbo.get(), GL_COLOR_ATTACHMENT1);
        glReadPixels(0, 0, w, h, GL_RED, GL_FLOAT, depth.data());
        glNamedFramebufferReadBuffer(fbo.get(), GL_COLOR_ATTACHMENT2);
        glReadPixels(0, 0, w, h, GL_RG_INTEGER, GL_UNSIGNED_INT, ids.data());
        gl::check_gl("reading the framebuffer back");
        const std::size_t particle_objects = scene->particles.size();
        constexpr float kInfinity = std::numeric_limits<float>::infinity();
        const float background[4] = {scene->background.x, scene->background.y, scene->background.z,
                                     0.0f};
        tbb::parallel_for(0, h, [&](int y) {
            const auto src_row = static_cast<std::size_t>(h - 1 - y) * static_cast<std::size_t>(w);
            const auto dst_row = static_cast<std::size_t>(y) * static_cast<std::size_t>(w);
            std::memcpy(&out.rgba[4 * dst_row], &color[4 * src_row], 4 * w * sizeof(float));
            for (int x = 0; x < w; ++x) {
                const std::size_t s = src_row + static_cast<std::size_t>(x);
                const std::size_t d = dst_row + static_cast<std::size_t>(x);
                // Every opaque surface writes its eye depth; uncleared targets hold nothing
                // meaningful where none did.
                const bool nothing = !has_translucency && !(depth[s] < kInfinity);
                if (nothing) {
                    std::memcpy(&out.rgba[4 * d], background, sizeof background);
                }
                const std::uint32_t object = nothing ? kNoObject : ids[2 * s];
                out.object[d] = object;
                out.depth[d] =
                    object == kNoObject ? std::numeric_limits<float>::infinity() : depth[s];
                if (object == kNoObject) {
                    out.id[d] = 0;
                } else if (object <= particle_objects) {
                    out.id[d] =
                        scene->particles[object - 1].id(batches[object - 1].source[ids[2 * s + 1]]);
                } else {
                    out.id[d] = ids[2 * s + 1];
                }
            }
        });
        out.scene_diagonal = bounds.diagonal();
    }
};

OpenGLRenderer::OpenGLRenderer(std::size_t chunk_particles) : impl_(std::make_unique<Impl>()) {
    if (chunk_particles == 0 || chunk_particles > (std::size_t{1} << 30)) {
        throw ValueError(fmt::format("{} particles a chunk: 1 to 2^30 expected", chunk_particles));
    }
    impl_->chunk_particles = chunk_particles;
}
OpenGLRenderer::~OpenGLRenderer() {
    // The GL objects go first, in this renderer's context (another may be current).
    try {
        impl_->context.make_current();
    } catch (const Error&) {
        // Nothing to free into: the context is gone.
    }
}

Capabilities OpenGLRenderer::capabilities() const {
    Capabilities c;
    c.exact_spheres = true;
    c.transparency = true;
    c.id_buffer = true;
    return c;
}

void OpenGLRenderer::set_scene(const Scene& scene) {
    scene.validate();
    auto& m = *impl_;
    m.context.make_current();
    const auto start = std::chrono::steady_clock::now();
    m.scene = &scene;
    m.bounds = scene.bounds();
    m.batches.clear();
    m.meshes.clear();
    m.tubes.clear();
    if (scene.particles.size() >= (1u << 15)) {
        throw ValueError("the opengl backend draws at most 32767 particle batches");
    }
    for (const auto& batch : scene.particles) {
        m.batches.push_back(gl::upload_particles(batch, m.chunk_particles));
        if (m.batches.back().chunks.size() > 0xffffu) {
            throw ValueError(fmt::format("particle batch '{}' is too large", batch.name));
        }
    }
    for (const auto& mesh : scene.meshes) {
        GpuMesh g;
        g.triangles = mesh.triangles.size();
        g.opacity = mesh.opacity;
        g.indices = mesh.triangles;
        g.vertex_scalar = !mesh.vertex_scalar.empty();
        g.colormap = mesh.coloring.mapping.colormap;
        g.lo = mesh.coloring.mapping.lo;
        g.hi = mesh.coloring.mapping.hi;
        const ColorMap* map = mesh.coloring.scalar.empty()
                                  ? nullptr
                                  : &ColorMap::named(mesh.coloring.mapping.colormap);
        std::vector<glm::vec4> data(2 * g.triangles);
        g.centroids.resize(g.triangles);
        for (std::size_t t = 0; t < g.triangles; ++t) {
            const auto& tri = mesh.triangles[t];
            const glm::vec3 a = mesh.vertices[tri.x];
            const glm::vec3 b = mesh.vertices[tri.y];
            const glm::vec3 c = mesh.vertices[tri.z];
            const glm::vec3 cross = glm::cross(b - a, c - a);
            const float len = glm::length(cross);
            data[2 * t] = glm::vec4(len > 0.0f ? cross / len : glm::vec3(0, 0, 1), 0.0f);
            data[2 * t + 1] = glm::vec4(shading::item_color(mesh.coloring, map, t), 0.0f);
            g.centroids[t] = (a + b + c) / 3.0f;
        }
        g.vertices =
            gl::make_buffer(mesh.vertices.size() * sizeof(glm::vec3), mesh.vertices.data());
        g.elements =
            gl::make_buffer(mesh.triangles.size() * sizeof(glm::uvec3), mesh.triangles.data());
        g.triangle_data = gl::make_buffer(data.size() * sizeof(glm::vec4), data.data());
        g.gpu_bytes = mesh.vertices.size() * sizeof(glm::vec3) +
                      mesh.triangles.size() * sizeof(glm::uvec3) + data.size() * sizeof(glm::vec4);
        GLuint vao = 0;
        glCreateVertexArrays(1, &vao);
        g.vertex_array = gl::VertexArray(vao);
        glVertexArrayVertexBuffer(vao, 0, g.vertices.get(), 0, sizeof(glm::vec3));
        glEnableVertexArrayAttrib(vao, 0);
        glVertexArrayAttribFormat(vao, 0, 3, GL_FLOAT, GL_FALSE, 0);
        glVertexArrayAttribBinding(vao, 0, 0);
        if (g.vertex_scalar) {
            g.vertex_scalars = gl::make_buffer(mesh.vertex_scalar.size() * sizeof(float),
                                               mesh.vertex_scalar.data());
            g.gpu_bytes += mesh.vertex_scalar.size() * sizeof(float);
            glVertexArrayVertexBuffer(vao, 1, g.vertex_scalars.get(), 0, sizeof(float));
            glEnableVertexArrayAttrib(vao, 1);
            glVertexArrayAttribFormat(vao, 1, 1, GL_FLOAT, GL_FALSE, 0);
            glVertexArrayAttribBinding(vao, 1, 1);
        }
        m.meshes.push_back(std::move(g));
    }
    for (const auto& set : scene.tubes) {
        GpuTubes g;
        const auto& col = set.coloring;
        g.color_mode = !col.colors.empty() ? 1 : !col.scalar.empty() ? 0 : 2;
        g.color = col.color;
        g.colormap = col.mapping.colormap;
        g.lo = col.mapping.lo;
        g.hi = col.mapping.hi;
        std::vector<glm::vec4> segments;
        for (std::size_t line = 0; line < set.line_count(); ++line) {
            for (std::uint32_t i = set.line_starts[line]; i + 1 < set.line_starts[line + 1]; ++i) {
                auto at = [&](std::uint32_t k) {
                    return g.color_mode == 1   ? glm::vec4(col.colors[k], 0.0f)
                           : g.color_mode == 0 ? glm::vec4(col.scalar[k], 0.0f, 0.0f, 0.0f)
                                               : glm::vec4(0.0f);
                };
                const auto line_bits = static_cast<std::uint32_t>(line);
                float line_float = 0.0f;
                std::memcpy(&line_float, &line_bits, sizeof line_float);
                segments.emplace_back(set.points[i], set.radius);
                segments.emplace_back(set.points[i + 1], line_float);
                segments.push_back(at(i));
                segments.push_back(at(i + 1));
            }
        }
        g.count = segments.size() / 4;
        g.segments = gl::make_buffer(segments.size() * sizeof(glm::vec4), segments.data());
        m.tubes.push_back(std::move(g));
    }
    glFinish();
    gl::check_gl("uploading the scene");
    m.has_translucency = false;
    for (const auto& g : m.batches) {
        m.has_translucency = m.has_translucency || g.has_translucent;
    }
    for (const auto& g : m.meshes) {
        // draw_translucent's rule for a mesh.
        m.has_translucency =
            m.has_translucency ||
            (g.triangles > 0 && !shading::is_opaque(g.opacity) && g.opacity > 0.0f);
    }
    m.upload_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void OpenGLRenderer::set_profiling(bool on) {
    impl_->profiling = on;
}

std::vector<std::pair<std::string, double>> OpenGLRenderer::last_frame_passes() const {
    const auto& m = *impl_;
    std::vector<std::pair<std::string, double>> out;
    if (!m.marked[Impl::kBegin] || !m.marked[Impl::kTranslucent]) {
        return out;
    }
    auto ms = [&](int a, int b) {
        return std::chrono::duration<double, std::milli>(m.marks[b] - m.marks[a]).count();
    };
    out.emplace_back("clearing the targets", ms(Impl::kBegin, Impl::kStart));
    // The last chunk's binning ends at kBinned; a frame without the compute rasteriser has
    // neither mark.
    if (m.marked[Impl::kBinned]) {
        out.emplace_back("rasterised (meshes, tubes, large spheres)",
                         ms(Impl::kStart, Impl::kRasterised));
        out.emplace_back("compute: earlier chunks", ms(Impl::kRasterised, Impl::kChunk));
        out.emplace_back("compute: counting", ms(Impl::kChunk, Impl::kCounted));
        out.emplace_back("compute: list offsets", ms(Impl::kCounted, Impl::kScanned));
        out.emplace_back("compute: filing", ms(Impl::kScanned, Impl::kBinned));
        out.emplace_back("compute: shading", ms(Impl::kBinned, Impl::kTilesShaded));
        out.emplace_back("translucent (sorted)", ms(Impl::kTilesShaded, Impl::kTranslucent));
    } else {
        out.emplace_back("rasterised (everything opaque)", ms(Impl::kStart, Impl::kRasterised));
        out.emplace_back("translucent (sorted)", ms(Impl::kRasterised, Impl::kTranslucent));
    }
    return out;
}

void OpenGLRenderer::render(const Camera& camera, const RenderSettings& settings,
                            Framebuffer& out) {
    impl_->draw_frame(camera, settings);
    impl_->read_back(out);
}

void OpenGLRenderer::draw(const Camera& camera, const RenderSettings& settings) {
    impl_->draw_frame(camera, settings);
    glFinish();
}

OpenGLStats OpenGLRenderer::stats() const {
    OpenGLStats s;
    s.context = impl_->context.description();
    for (const auto& b : impl_->batches) {
        s.particle_gpu_bytes += b.gpu_bytes;
    }
    if (impl_->scene != nullptr) {
        for (const auto& b : impl_->scene->particles) {
            s.particles += b.size();
        }
    }
    s.gpu_bytes = s.particle_gpu_bytes;
    for (const auto& m : impl_->meshes) {
        s.gpu_bytes += m.gpu_bytes;
    }
    for (const auto& t : impl_->tubes) {
        s.gpu_bytes += t.count * 4 * sizeof(glm::vec4);
    }
    s.upload_seconds = impl_->upload_seconds;
    s.sort_seconds = impl_->sort_seconds;
    return s;
}

}  // namespace granary::render
