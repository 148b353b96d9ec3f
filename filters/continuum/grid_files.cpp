#include "filters/continuum/grid_files.h"

#include <fmt/format.h>

#include <filesystem>

#include "core/error.h"
#include "core/log.h"
#include "filters/continuum/store_particles.h"
#include "filters/continuum/time_average.h"
#include "formats/vdb/vdb_file.h"

#ifndef GRANARY_VERSION
#error "GRANARY_VERSION is set by filters/continuum/coarse_grain.cmake"
#endif

namespace granary::continuum {
namespace {

// The particles that reach the box: those inside it grown by the kernel's reach.
std::optional<store::Box> read_box(const CoarseGrainSettings& s) {
    if (!s.box) {
        return std::nullopt;
    }
    store::Box b = *s.box;
    for (int a = 0; a < 3; ++a) {
        b[a] -= s.kernel.reach();
        b[3 + a] += s.kernel.reach();
    }
    return b;
}

grid::GridFileMetadata file_metadata(const store::Store& store, const GridRunRequest& r,
                                     const GridFileSummary& f, bool mass_from_density) {
    grid::GridFileMetadata m;
    m.strings["kernel"] = "gaussian";
    m.strings["source"] = std::filesystem::absolute(store.path()).lexically_normal().string();
    m.strings["granary_version"] = GRANARY_VERSION;
    m.strings["fields"] = fmt::format("{}", fmt::join(f.grids, ","));
    m.strings["normalisation"] = r.settings.conserve ? "conserve" : "continuous";
    m.numbers["time"] = f.time;
    m.numbers["width"] = r.settings.kernel.width;
    m.numbers["cutoff"] = r.settings.kernel.cutoff;
    m.numbers["voxel_size"] = r.settings.voxel_size;
    m.integers["step"] = static_cast<std::int64_t>(f.step);
    m.integers["time_window"] = static_cast<std::int64_t>(f.last_step - f.first_step + 1);
    m.integers["time_window_first_step"] = static_cast<std::int64_t>(f.first_step);
    m.integers["time_window_last_step"] = static_cast<std::int64_t>(f.last_step);
    m.integers["particles"] = static_cast<std::int64_t>(f.particles);
    if (mass_from_density) {
        m.numbers["particle_density"] = r.particle_density;
    }
    return m;
}

}  // namespace

double default_width(const store::Store& store, std::size_t step) {
    return 0.5 * median_diameter(store, step);
}

std::vector<GridFileSummary> write_grid_files(const store::Store& store,
                                              const GridRunRequest& request,
                                              const std::function<void()>& on_step) {
    const CgReadOptions read{.particle_density = request.particle_density,
                             .box = read_box(request.settings)};
    std::vector<GridFileSummary> out;
    CgStep loaded;
    for (const auto& [step, file] : request.outputs) {
        GridFileSummary f;
        f.step = step;
        f.time = store.manifest().steps.at(step).time;
        f.file = file;
        std::tie(f.first_step, f.last_step) =
            window_around(step, request.time_window, store.step_count());
        std::vector<grid::VoxelGrid> grids;
        TimeAverage average(request.fields, request.settings.voxel_size);
        for (std::size_t s = f.first_step; s <= f.last_step; ++s) {
            with_context(fmt::format("coarse-graining step {} of '{}'", s, store.path().string()),
                         [&] {
                             load_cg_step(store, s, request.fields, read, loaded);
                             grids = coarse_grain(loaded.particles, request.fields,
                                                  request.settings);
                         });
            f.particles += loaded.particles.count();
            if (f.first_step != f.last_step) {
                average.add(grids);
            }
            on_step();
        }
        if (f.first_step != f.last_step) {
            grids = average.result();
        }
        for (const auto& g : grids) f.grids.push_back(g.name);
        f.active_voxels = grids.empty() ? 0 : grids.front().topology->active_voxel_count();
        f.leaves = grids.empty() ? 0 : grids.front().topology->leaf_count();
        grid::write_vdb(file, grids, file_metadata(store, request, f, loaded.mass_from_density));
        out.push_back(std::move(f));
    }
    return out;
}

}  // namespace granary::continuum
