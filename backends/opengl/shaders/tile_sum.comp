// Per tile, one invocation: where each depth bucket's list starts within the tile's lists, which
// buckets hold any sphere, and the tile's total for tile_scan.comp; the large spheres' counts are zeroed for tile_fill.comp
// to count them again (the small ones' stay: the large ones are filed after them).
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
        tile_offset[t] = sum;
        const uint n = tile_count[t] + tile_count_large[t];
        sum += n;
        filled |= n > 0u ? 1u << b : 0u;
        tile_count_large[t] = 0u;
    }
    tile_base[tile] = sum;
    tile_buckets[tile] = filled;
}
