// Where each tile's lists start: an exclusive prefix sum, in place, of the tiles' totals by one
// work group (each invocation sums a run of tiles, then the runs' totals are scanned in shared
// memory).
layout(local_size_x = 1024) in;

shared uint run_total[1024];

void main() {
    const uint tiles = uint(tiles_x() * tiles_y());
    const uint per = (tiles + 1023u) / 1024u;
    const uint first = gl_LocalInvocationID.x * per;
    const uint end = min(first + per, tiles);
    uint sum = 0u;
    for (uint t = first; t < end; ++t) {
        sum += tile_base[t];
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
        const uint n = tile_base[t];
        tile_base[t] = at;
        at += n;
    }
    if (gl_LocalInvocationID.x == 1023u) {
        tile_base[tiles] = run_total[1023];
    }
}
