// The tiles' list offsets: an exclusive prefix sum of the counts by one work group (each
// invocation sums a run of tiles, then the runs' totals are scanned in shared memory); the
// counts are zeroed for tile_fill.comp to count again.
layout(local_size_x = 1024) in;

shared uint run_total[1024];

void main() {
    const uint tiles = uint(tiles_x() * tiles_y());
    const uint per = (tiles + 1023u) / 1024u;
    const uint first = gl_LocalInvocationID.x * per;
    const uint end = min(first + per, tiles);
    uint sum = 0u;
    for (uint t = first; t < end; ++t) {
        sum += tile_count[t];
    }
    run_total[gl_LocalInvocationID.x] = sum;
    barrier();
    // Hillis–Steele inclusive scan of the 1024 run totals.
    for (uint step = 1u; step < 1024u; step <<= 1u) {
        const uint k = gl_LocalInvocationID.x;
        const uint add = k >= step ? run_total[k - step] : 0u;
        barrier();
        run_total[k] += add;
        barrier();
    }
    uint at = gl_LocalInvocationID.x == 0u ? 0u : run_total[gl_LocalInvocationID.x - 1u];
    for (uint t = first; t < end; ++t) {
        tile_offset[t] = at;
        at += tile_count[t];
        tile_count[t] = 0u;
    }
    if (gl_LocalInvocationID.x == 1023u) {
        tile_offset[tiles] = run_total[1023];
    }
}
