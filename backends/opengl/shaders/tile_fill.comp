// Writes each small opaque sphere of the chunk into its bucket's list in the tiles it reaches; the list
// capacity (u_capacity) was checked against the total the scan found.
layout(local_size_x = 256) in;

uniform uint u_capacity;

void main() {
    const uint i = gl_GlobalInvocationID.x;
    ivec2 lo;
    ivec2 hi;
    if (i >= u_count || !sphere_pixels(i, lo, hi)) {
        return;
    }
    const int nx = tiles_x();
    const uvec4 p = packed_particle[i];
    const uint bucket = depth_bucket(lowest_depth(uintBitsToFloat(p.xyz), particle_radius(p.w)));
    for (int ty = lo.y / kTile; ty <= hi.y / kTile; ++ty) {
        for (int tx = lo.x / kTile; tx <= hi.x / kTile; ++tx) {
            const uint tile = uint(ty * nx + tx);
            const uint t = tile * kBuckets + bucket;
            const uint at = tile_base[tile] + tile_offset[t] + atomicAdd(tile_count[t], 1u);
            if (at < u_capacity) {
                tile_list[at] = i;
            }
        }
    }
}
