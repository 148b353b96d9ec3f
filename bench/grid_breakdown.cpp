#include "bench/grid_breakdown.h"

#include <tbb/global_control.h>

#include <array>
#include <optional>
#include <vector>

#include "filters/continuum/coarse_grain.h"
#include "filters/continuum/store_particles.h"
#include "formats/vdb/vdb_file.h"

namespace granary::bench {
namespace {

// Runs `f` and returns its wall and CPU time.
template <typename F>
Times timed(F&& f) {
    const Stopwatch watch;
    f();
    return watch.elapsed();
}

struct PhaseSamples {
    std::array<std::vector<double>, 5> wall;
    std::array<std::vector<double>, 5> cpu;
    void add(const std::array<Times, 5>& t) {
        for (std::size_t k = 0; k < t.size(); ++k) {
            wall[k].push_back(t[k].wall);
            cpu[k].push_back(t[k].cpu);
        }
    }
    [[nodiscard]] Times at(std::size_t k) const { return {median(wall[k]), median(cpu[k])}; }
};

}  // namespace

GridPhases grid_phases(const std::filesystem::path& store_path, std::size_t step, double voxel,
                       double width, double cutoff, const std::filesystem::path& out, int reps) {
    const auto fields =
        continuum::parse_fields("solid_fraction,density,velocity,granular_temperature");
    continuum::CoarseGrainSettings settings;
    settings.voxel_size = voxel;
    settings.kernel.width = width;
    settings.kernel.cutoff = cutoff;
    PhaseSamples samples;
    GridPhases phases;
    for (int r = 0; r < reps + 1; ++r) {
        std::array<Times, 5> t;
        std::optional<store::Store> store;
        t[0] = timed([&] { store.emplace(store::Store::open(store_path)); });
        continuum::CgStep loaded;
        t[1] = timed([&] { continuum::load_cg_step(*store, step, fields, {}, loaded); });
        std::vector<grid::VoxelGrid> grids;
        t[2] = timed([&] { grids = continuum::coarse_grain(loaded.particles, fields, settings); });
        t[3] = timed([&] {
            const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
            (void)continuum::coarse_grain(loaded.particles, fields, settings);
        });
        t[4] = timed([&] { grid::write_vdb(out, grids, {}); });
        phases.active_voxels = grids.front().topology->active_voxel_count();
        if (r > 0) {
            samples.add(t);
        }
    }
    phases.open = samples.at(0);
    phases.load = samples.at(1);
    phases.coarse_grain = samples.at(2);
    phases.coarse_grain_single = samples.at(3);
    phases.write = samples.at(4);
    return phases;
}

}  // namespace granary::bench
