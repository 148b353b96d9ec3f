// Counts, per 8 × 8 tile and depth bucket, the small opaque spheres of the chunk whose pixels
// reach into it, and notes how each sphere was binned; a sphere of at most 2 × 2 tiles keeps the
// slots its atomics gave it, so that tile_fill.comp needs neither atomics nor its bounds again.
layout(local_size_x = 256) in;

void main() {
    const uint i = gl_GlobalInvocationID.x;
    if (i >= u_count) {
        return;
    }
    ivec2 lo;
    ivec2 hi;
    if (!sphere_pixels(i, lo, hi)) {
        sphere_bin[i] = kNotBinned;
        return;
    }
    const int nx = tiles_x();
    const uvec4 p = particle_at(i);
    const uint bucket = depth_bucket(lowest_depth(uintBitsToFloat(p.xyz), particle_radius(p.w)));
    const ivec2 first = lo / kTile;
    const ivec2 last = hi / kTile;
    if (all(lessThanEqual(last - first, ivec2(1))) && first.x < 4096 && first.y < 4096) {
        uvec4 slots = uvec4(0u);
        for (int ty = first.y; ty <= last.y; ++ty) {
            for (int tx = first.x; tx <= last.x; ++tx) {
                slots[(ty - first.y) * 2 + tx - first.x] =
                    atomicAdd(tile_count[uint(ty * nx + tx) * kBuckets + bucket], 1u);
            }
        }
        sphere_slots[i] = slots;
        sphere_bin[i] = binned_small(first, last - first, bucket);
        return;
    }
    for (int ty = first.y; ty <= last.y; ++ty) {
        for (int tx = first.x; tx <= last.x; ++tx) {
            atomicAdd(tile_count_large[uint(ty * nx + tx) * kBuckets + bucket], 1u);
        }
    }
    // A large one keeps its tiles and bucket where a small one keeps its slots.
    sphere_slots[i] = uvec4(uint(first.x) | (uint(first.y) << 16),
                            uint(last.x) | (uint(last.y) << 16), bucket, 0u);
    sphere_bin[i] = kBinnedLarge;
}
