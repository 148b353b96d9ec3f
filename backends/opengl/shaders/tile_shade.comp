// The compute rasteriser's shading of one chunk: each pixel's nearest small sphere, shaded once.
// Pixels go four at a time, a column of four rays of one 8 × 8 tile: they walk the tile's list
// bucket by bucket, near to far, skipping the empty ones, testing the spheres and keeping each
// ray's nearest (the lowest index on a tie, so the result does not depend on the list's order);
// the walk stops at the first bucket that begins beyond the depths the four have, which no sphere
// there can beat; each pixel is shaded if its sphere is nearer than what is already there
// (rasterised geometry, earlier chunks). No atomics, no shared memory and no barriers: on
// llvmpipe a barrier turns the whole shader into coroutines, which cost more than all the tests.
//
// With LANES_ARE_TILES (CPU rasterisers, which run eight invocations as one SIMD vector) an
// invocation takes a whole tile, its 16 columns one after the other, so that a vector's lanes
// fetch eight different spheres rather than one sphere eight times. Otherwise (GPUs) a work
// group takes a tile, an invocation one column (rows y, y + 2, y + 4, y + 6).
#ifdef LANES_ARE_TILES
layout(local_size_x = 8) in;
#else
layout(local_size_x = 8, local_size_y = 2) in;
#endif
const int kRows = 4;

layout(std430, binding = 2) readonly buffer Colors {
    float item_color[];
};
layout(binding = 0, rgba32f) uniform image2D u_color_image;
layout(binding = 1, r32f) uniform image2D u_eye_depth;
layout(binding = 2, rg32ui) uniform uimage2D u_ids;

uniform uint u_object;
uniform uint u_index_base;

// How far below a bucket's start (in buckets) a depth must lie to stop there: the binning and
// this shader compute bucket_position apart, and may round differently by an ulp.
const float kBucketMargin = 1e-3;

// Colour, eye depth and ID of pixel px, whose nearest sphere is sphere best at eye depth
// best_depth.
void shade_pixel(ivec2 px, vec3 origin, vec3 direction, uint best, float best_depth) {
    const uvec4 p = particle_at(best);
    const vec3 center = uintBitsToFloat(p.xyz);
    const float r = particle_radius(p.w);
    const float t = max(sphere_entry(origin, direction, center, r), 0.0);
    const vec3 hit = origin + t * direction;
    const vec3 view = -direction;
    const vec3 item = u_color_mode == 1 ? vec3(item_color[3u * best], item_color[3u * best + 1u],
                                               item_color[3u * best + 2u])
                                        : vec3(0.0);
    const vec3 color = shade(particle_color(p.w, item), facing((hit - center) / r, view), view);
    imageStore(u_color_image, px, vec4(color, 1.0));
    imageStore(u_eye_depth, px, vec4(max(best_depth, 0.0)));
    imageStore(u_ids, px, uvec4(u_object, u_index_base + best, 0u, 0u));
}

// The column of kRows pixels from first_px down, rows row_step apart, of tile `tile` (whose
// lists start at base and end at last; first_k is its first filled bucket's start).
void walk_column(uint tile, uint filled, uint base, uint last, uint first_k, ivec2 first_px,
                 int row_step) {
    if (first_px.x >= int(frame.extent.z) || first_px.y >= int(frame.extent.w)) {
        return;
    }
    vec3 origin[kRows];
    vec3 direction[kRows];
    float cosine[kRows];
    float best_depth[kRows];
    uint best[kRows];
    float farthest = 0.0;
    for (int j = 0; j < kRows; ++j) {
        const ivec2 px = first_px + ivec2(0, row_step * j);
        pixel_ray(vec2(px) + 0.5, origin[j], direction[j]);
        cosine[j] = dot(direction[j], frame.forward.xyz);
        // Rows below the image take part in the walk but are never drawn.
        best_depth[j] = px.y < int(frame.extent.w) ? imageLoad(u_eye_depth, px).r : 0.0;
        best[j] = 0xffffffffu;
        farthest = max(farthest, best_depth[j]);
    }
    uint k = first_k;
    while (filled != 0u) {
        const uint b = uint(findLSB(filled));
        if (bucket_position(farthest) + kBucketMargin < float(b)) {
            break;
        }
        filled &= filled - 1u;
        // Empty buckets have no entries: this one ends where the next filled one starts.
        const uint end = filled == 0u ? last : base + bucket_offset(tile, uint(findLSB(filled)));
        for (; k < end; ++k) {
            const uint i = texelFetch(u_tile_list, int(k)).r;
            const uvec4 p = particle_at(i);
            const vec3 c = uintBitsToFloat(p.xyz);
            const float r = particle_radius(p.w);
#ifndef MODE_EXACT
            const float flat_depth = to_eye(c).z;
#endif
            for (int j = 0; j < kRows; ++j) {
                const float t = sphere_entry(origin[j], direction[j], c, r);
#ifdef MODE_EXACT
                const float depth = t * cosine[j];
#else
                const float depth = flat_depth;
#endif
                const bool tie = depth == best_depth[j] && best[j] != 0xffffffffu && i < best[j];
                if (t >= 0.0 && (depth < best_depth[j] || tie)) {
                    best_depth[j] = depth;
                    best[j] = i;
                }
            }
        }
        farthest = max(max(best_depth[0], best_depth[1]), max(best_depth[2], best_depth[3]));
    }
    for (int j = 0; j < kRows; ++j) {
        const ivec2 px = first_px + ivec2(0, row_step * j);
        if (best[j] != 0xffffffffu && px.y < int(frame.extent.w)) {
            shade_pixel(px, origin[j], direction[j], best[j], best_depth[j]);
        }
    }
}

void main() {
    const int nx = tiles_x();
#ifdef LANES_ARE_TILES
    const uint tile = gl_GlobalInvocationID.x;
    if (tile >= uint(nx * tiles_y())) {
        return;
    }
#else
    const uint tile = gl_WorkGroupID.y * uint(nx) + gl_WorkGroupID.x;
#endif
    const uint filled = texelFetch(u_tile_buckets, int(tile)).r;
    if (filled == 0u) {
        return;  // an empty tile (most of a typical image) costs one load
    }
    const uint base = tile_start(tile);
    const uint last = tile_start(tile + 1u);
    const uint first_k = base + bucket_offset(tile, uint(findLSB(filled)));
    const ivec2 corner = ivec2(int(tile) % nx, int(tile) / nx) * kTile;
#ifdef LANES_ARE_TILES
    for (int g = 0; g < 16; ++g) {
        walk_column(tile, filled, base, last, first_k, corner + ivec2(g & 7, (g >> 3) * kRows), 1);
    }
#else
    walk_column(tile, filled, base, last, first_k, corner + ivec2(gl_LocalInvocationID.xy), 2);
#endif
}
