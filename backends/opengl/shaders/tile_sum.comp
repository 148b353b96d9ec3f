// Per tile, one invocation: where each filled depth bucket's list starts within the tile's lists
// (nothing reads an empty one's), which buckets hold any sphere, and the tile's total for
// tile_scan.comp. The counts are read as buffer textures; the large spheres' counts are zeroed
// after this pass for tile_fill.comp to count them again.
layout(local_size_x = 256) in;

void main() {
    const uint tile = gl_GlobalInvocationID.x;
    if (tile >= uint(tiles_x() * tiles_y())) {
        return;
    }
    uint sum = 0u;
    uint filled = 0u;
    for (uint b = 0u; b < kBuckets; ++b) {
        const uint t = tile * kBuckets + b;
        const uint n =
            texelFetch(u_tile_counts, int(t)).r + texelFetch(u_tile_counts_large, int(t)).r;
        if (n > 0u) {
            tile_offset[t] = sum;
            filled |= 1u << b;
        }
        sum += n;
    }
    tile_base[tile] = sum;
    tile_buckets[tile] = filled;
}
