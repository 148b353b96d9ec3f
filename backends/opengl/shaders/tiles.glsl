// The compute rasteriser's binning (tile_count.comp, tile_fill.comp, tile_shade.comp): the
// pixels a small opaque sphere can cover, the 8 × 8 tiles they lie in, and the depth bucket it
// is filed under in each: a tile's list is kBuckets lists, one after the other, of the spheres
// whose nearest possible depth lies in each of kBuckets equal slices of the scene's depths, near
// to far. A pixel can then stop at the first slice that begins beyond what it already has.

layout(std430, binding = 3) readonly buffer Opacities {
    float item_opacity[];
};
// Per tile and bucket ([tile * kBuckets + bucket]): the spheres of at most 2 × 2 tiles, each of
// which notes its slot in every tile's list as it counts itself (tile_count.comp), so that
// tile_fill.comp files it without atomics; and the larger ones, counted apart and filed after
// them with an atomic each.
layout(std430, binding = 11) buffer TileCount {
    uint tile_count[];
};
layout(std430, binding = 15) buffer TileCountLarge {
    uint tile_count_large[];  // counted, then zeroed (tile_sum.comp) and filled so far
};
// Per sphere of the chunk: how tile_count.comp binned it (see binned_small), and, for a small
// one, its slots in the lists of its tiles (x then y: [dy * 2 + dx]); for a large one its first
// and last tile (x | y << 16) and its bucket.
layout(std430, binding = 16) buffer SphereBin {
    uint sphere_bin[];
};
layout(std430, binding = 17) buffer SphereSlots {
    uvec4 sphere_slots[];
};
layout(std430, binding = 12) buffer TileOffset {
    uint tile_offset[];  // where each bucket's list starts within its tile's (tile_sum.comp)
};
layout(std430, binding = 14) buffer TileBase {
    uint tile_base[];  // each tile's spheres (tile_sum.comp), then where its lists start
};                     // (tile_scan.comp); [tiles]: the total
layout(std430, binding = 18) buffer TileBuckets {
    uint tile_buckets[];  // per tile: bit b set when bucket b holds a sphere (tile_sum.comp)
};
layout(std430, binding = 13) buffer TileList {
    uint tile_list[];  // sphere indices of the chunk, tile by tile, bucket by bucket
};
// The same offsets, lists and bins, read as buffer textures where they are read most.
layout(binding = 5) uniform usamplerBuffer u_tile_list;
layout(binding = 6) uniform usamplerBuffer u_tile_base;
layout(binding = 7) uniform usamplerBuffer u_tile_offset;
layout(binding = 8) uniform usamplerBuffer u_sphere_bin;
layout(binding = 9) uniform usamplerBuffer u_sphere_slots;
layout(binding = 10) uniform usamplerBuffer u_tile_buckets;
layout(binding = 12) uniform usamplerBuffer u_tile_counts;
layout(binding = 13) uniform usamplerBuffer u_tile_counts_large;

uniform uint u_count;
uniform float u_largest_area;  // pixels: spheres with larger bounds are drawn as quads

const int kTile = 8;
// opengl_renderer.cpp's kDepthBuckets; at most 32 (5 bits of sphere_bin, a bit of tile_buckets)
const uint kBuckets = 32u;

// A bound below every eye depth sphere (c, r) gives a pixel, in either mode (exact depth is at
// least c_z - r; flat mode draws the centre's depth).
float lowest_depth(vec3 c, float r) {
    return to_eye(c).z - r;
}

// Where eye depth d lies among the buckets, continuously: bucket k holds [k, k + 1). The scene's
// depths run from depth_range.w to depth_range.y; anything nearer or farther is clamped into the
// first or last bucket.
float bucket_position(float d) {
    const float lo = frame.depth_range.w;
    const float scale = float(kBuckets) / max(frame.depth_range.y - lo, 1e-30);
    return clamp((d - lo) * scale, 0.0, float(kBuckets) - 0.5);
}

uint depth_bucket(float d) {
    return uint(bucket_position(d));
}

// sphere_bin values: 0 not this rasteriser's, 1 large (binned again by tile_fill.comp), else a
// small one: bit 31 set, first tile x (bits 0-11) and y (12-23), one more tile across (24) and
// down (25), bucket (26-30).
const uint kNotBinned = 0u;
const uint kBinnedLarge = 1u;
uint binned_small(ivec2 first_tile, ivec2 more, uint bucket) {
    return 0x80000000u | uint(first_tile.x) | (uint(first_tile.y) << 12) | (uint(more.x) << 24) |
           (uint(more.y) << 25) | (bucket << 26);
}

// Where tile's lists start in tile_list; bucket b's start there plus its offset.
uint tile_start(uint tile) {
    return texelFetch(u_tile_base, int(tile)).r;
}
uint bucket_offset(uint tile, uint b) {
    return texelFetch(u_tile_offset, int(tile * kBuckets + b)).r;
}

int tiles_x() {
    return (int(frame.extent.z) + kTile - 1) / kTile;
}
int tiles_y() {
    return (int(frame.extent.w) + kTile - 1) / kTile;
}

// The pixels [lo, hi] (inclusive, clamped to the image) whose centres can lie inside sphere i,
// when it is this rasteriser's (opaque in this pass, on screen, small enough).
bool sphere_pixels(uint i, out ivec2 lo, out ivec2 hi) {
    const uvec4 p = particle_at(i);
    const float a = u_opacity_mode == 1 ? item_opacity[i] : u_opacity;
    vec2 c;
    vec2 h;
    if (!in_this_pass(a) || !sphere_bounds(uintBitsToFloat(p.xyz), particle_radius(p.w), c, h) ||
        !on_screen(c, h)) {
        return false;
    }
    const vec2 size = frame.extent.zw;
    const vec2 flo = max(ceil((c - h) * 0.5 * size + 0.5 * size - 0.5), vec2(0.0));
    const vec2 fhi = min(floor((c + h) * 0.5 * size + 0.5 * size - 0.5), size - 1.0);
    if (any(lessThan(fhi, flo)) || (fhi.x - flo.x + 1.0) * (fhi.y - flo.y + 1.0) > u_largest_area) {
        return false;
    }
    lo = ivec2(flo);
    hi = ivec2(fhi);
    return true;
}
