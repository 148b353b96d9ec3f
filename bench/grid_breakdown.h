#pragma once
// Where one step of `granary grid` spends its time, in process: the library calls that
// write_grid_files makes (store opened, step loaded, coarse-grained, .vdb written), timed one by
// one, with the coarse-graining also run on one thread (MercuryCG's figure is one thread's).

#include <cstddef>
#include <filesystem>
#include <string>

#include "bench/bench_timing.h"

namespace granary::bench {

struct GridPhases {
    Times open;                 ///< store::Store::open
    Times load;                 ///< continuum::load_cg_step (read, radii, masses)
    Times coarse_grain;         ///< continuum::coarse_grain, all threads
    Times coarse_grain_single;  ///< the same on one thread
    Times write;                ///< grid::write_vdb
    std::size_t active_voxels = 0;
};

/// Medians of `reps` runs after one that warms, of the four default fields of `step` at voxel
/// size `voxel`, Gaussian width `width` cut at `cutoff` widths, written to `out`.
GridPhases grid_phases(const std::filesystem::path& store, std::size_t step, double voxel,
                       double width, double cutoff, const std::filesystem::path& out, int reps);

}  // namespace granary::bench
