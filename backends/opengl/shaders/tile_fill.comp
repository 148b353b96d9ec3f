// Writes each small opaque sphere of the chunk into its bucket's list in the tiles it reaches:
// a sphere of at most 2 × 2 tiles at the slots tile_count.comp noted, a larger one (its tiles and
// bucket noted too) after them with an atomic. The list capacity (u_capacity) was checked against
// the total the scan found.
layout(local_size_x = 256) in;

uniform uint u_capacity;

void file_at(uint at, uint i) {
    if (at < u_capacity) {
        tile_list[at] = i;
    }
}

void main() {
    const uint i = gl_GlobalInvocationID.x;
    if (i >= u_count) {
        return;
    }
    const uint bin = texelFetch(u_sphere_bin, int(i)).r;
    const int nx = tiles_x();
    if ((bin & 0x80000000u) != 0u) {
        const ivec2 first = ivec2(bin & 0xfffu, (bin >> 12) & 0xfffu);
        const ivec2 last = first + ivec2((bin >> 24) & 1u, (bin >> 25) & 1u);
        const uint bucket = (bin >> 26) & 0x1fu;
        const uvec4 slots = texelFetch(u_sphere_slots, int(i));
        for (int ty = first.y; ty <= last.y; ++ty) {
            for (int tx = first.x; tx <= last.x; ++tx) {
                const uint tile = uint(ty * nx + tx);
                file_at(tile_start(tile) + bucket_offset(tile, bucket) +
                            slots[(ty - first.y) * 2 + tx - first.x],
                        i);
            }
        }
        return;
    }
    if (bin != kBinnedLarge) {
        return;
    }
    const uvec4 noted = texelFetch(u_sphere_slots, int(i));
    const ivec2 first = ivec2(noted.x & 0xffffu, noted.x >> 16);
    const ivec2 last = ivec2(noted.y & 0xffffu, noted.y >> 16);
    const uint bucket = noted.z;
    for (int ty = first.y; ty <= last.y; ++ty) {
        for (int tx = first.x; tx <= last.x; ++tx) {
            const uint tile = uint(ty * nx + tx);
            const uint t = tile * kBuckets + bucket;
            file_at(tile_start(tile) + bucket_offset(tile, bucket) + tile_count[t] +
                        atomicAdd(tile_count_large[t], 1u),
                    i);
        }
    }
}
