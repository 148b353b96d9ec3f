// The compute rasteriser's binning (tile_count.comp, tile_fill.comp, tile_shade.comp): the
// pixels a small opaque sphere can cover, and the 8 × 8 tiles they lie in.

layout(std430, binding = 1) readonly buffer Packed {
    uvec4 packed_particle[];  // x y z bits, word
};
layout(std430, binding = 3) readonly buffer Opacities {
    float item_opacity[];
};
layout(std430, binding = 11) buffer TileCount {
    uint tile_count[];  // spheres per tile (tile_count.comp), then filled so far (tile_fill.comp)
};
layout(std430, binding = 12) buffer TileOffset {
    uint tile_offset[];  // where each tile's list starts; [tiles] is the total
};
layout(std430, binding = 13) buffer TileList {
    uint tile_list[];  // sphere indices of the chunk, tile by tile
};

uniform uint u_count;
uniform float u_largest_area;  // pixels: spheres with larger bounds are drawn as quads

const int kTile = 8;

int tiles_x() {
    return (int(frame.extent.z) + kTile - 1) / kTile;
}
int tiles_y() {
    return (int(frame.extent.w) + kTile - 1) / kTile;
}

// The pixels [lo, hi] (inclusive, clamped to the image) whose centres can lie inside sphere i,
// when it is this rasteriser's (opaque in this pass, on screen, small enough).
bool sphere_pixels(uint i, out ivec2 lo, out ivec2 hi) {
    const uvec4 p = packed_particle[i];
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
