// Counts, per 8 × 8 tile and depth bucket, the small opaque spheres of the chunk whose pixels reach into it.
layout(local_size_x = 256) in;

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
            atomicAdd(tile_count[uint(ty * nx + tx) * kBuckets + bucket], 1u);
        }
    }
}
