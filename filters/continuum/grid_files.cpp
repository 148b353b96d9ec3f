#include "filters/continuum/grid_files.h"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <iterator>
#include <optional>

#include "core/error.h"
#include "core/log.h"
#include "filters/continuum/fluid_resample.h"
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

namespace {

// Seconds since the last lap (or since construction).
class Stopwatch {
  public:
    double lap() {
        const auto now = std::chrono::steady_clock::now();
        const double s = std::chrono::duration<double>(now - last_).count();
        last_ = now;
        return s;
    }

  private:
    std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

std::vector<std::string> names_of(const std::vector<grid::VoxelGrid>& grids) {
    std::vector<std::string> out;
    out.reserve(grids.size());
    for (const auto& g : grids) {
        out.push_back(g.name);
    }
    return out;
}

// The fluid parts' grids at step s, the parts' grids one after the other.
std::vector<grid::VoxelGrid> fluid_grids(const store::Store& store, std::size_t s,
                                         const GridRunRequest& r) {
    std::vector<grid::VoxelGrid> out;
    for (const auto& part : r.fluid_parts) {
        auto grids = resample_store_fluid(store, s, part, r.settings.voxel_size, r.settings.box);
        std::move(grids.begin(), grids.end(), std::back_inserter(out));
    }
    return out;
}

// Running averages over a window; a window of one step passes its grids through.
class WindowGrids {
  public:
    WindowGrids(const GridRunRequest& r, bool averaging)
        : averaging_(averaging), particles_(r.fields, r.settings.voxel_size) {}
    void add(std::vector<grid::VoxelGrid> particles, std::vector<grid::VoxelGrid> fluid) {
        if (!averaging_) {
            last_ = std::move(particles);
            std::move(fluid.begin(), fluid.end(), std::back_inserter(last_));
            return;
        }
        particles_.add(particles);
        if (!fluid.empty()) {
            if (!fluid_) {
                fluid_.emplace(names_of(fluid), true, fluid.front().voxel_size());
            }
            fluid_->add(fluid);
        }
    }
    std::vector<grid::VoxelGrid> result() {
        if (!averaging_) {
            return std::move(last_);
        }
        auto out = particles_.result();
        if (fluid_) {
            auto f = fluid_->result();
            std::move(f.begin(), f.end(), std::back_inserter(out));
        }
        return out;
    }

  private:
    bool averaging_;
    TimeAverage particles_;
    std::optional<TimeAverage> fluid_;
    std::vector<grid::VoxelGrid> last_;
};

// Whether the store's decoded columns of step `s` help the read that follows, of `next`: only
// a later step of the same chunk decodes on from them. Otherwise their memory is worth more to
// the coarse-graining (a fresh page costs a fault; a heap page freed is reused).
bool decoded_help(const store::Store& store, std::size_t s, std::optional<std::size_t> next) {
    const auto& steps = store.manifest().steps;
    return next && *next > s && steps.at(*next).chunk == steps.at(s).chunk;
}

// The step read after step `s` of output `k`'s window, if any.
std::optional<std::size_t> read_after(const store::Store& store, const GridRunRequest& r,
                                      std::size_t k, std::size_t s, std::size_t last) {
    if (s < last) {
        return s + 1;
    }
    if (k + 1 < r.outputs.size()) {
        return window_around(r.outputs[k + 1].first, r.time_window, store.step_count()).first;
    }
    return std::nullopt;
}

}  // namespace

std::vector<GridFileSummary> write_grid_files(const store::Store& store,
                                              const GridRunRequest& request,
                                              const std::function<void()>& on_step) {
    const CgReadOptions read{.particle_density = request.particle_density,
                             .box = read_box(request.settings)};
    std::vector<GridFileSummary> out;
    CgStep loaded;
    for (std::size_t k = 0; k < request.outputs.size(); ++k) {
        const auto& [step, file] = request.outputs[k];
        GridFileSummary f;
        f.step = step;
        f.time = store.manifest().steps.at(step).time;
        f.file = file;
        std::tie(f.first_step, f.last_step) =
            window_around(step, request.time_window, store.step_count());
        WindowGrids window(request, f.first_step != f.last_step);
        for (std::size_t s = f.first_step; s <= f.last_step; ++s) {
            with_context(
                fmt::format("coarse-graining step {} of '{}'", s, store.path().string()), [&] {
                    Stopwatch clock;
                    const bool help =
                        decoded_help(store, s, read_after(store, request, k, s, f.last_step));
                    store.keep_decoded(help);
                    load_cg_step(store, s, request.fields, read, loaded);
                    if (!help) {
                        store.release_decoded();  // what an earlier read kept
                    }
                    f.read_seconds += clock.lap();
                    window.add(coarse_grain(loaded.particles, request.fields, request.settings),
                               fluid_grids(store, s, request));
                    f.compute_seconds += clock.lap();
                });
            f.particles += loaded.particles.count();
            on_step();
        }
        const auto grids = window.result();
        f.grids = names_of(grids);
        f.active_voxels = grids.empty() ? 0 : grids.front().topology->active_voxel_count();
        f.leaves = grids.empty() ? 0 : grids.front().topology->leaf_count();
        const auto metadata = file_metadata(store, request, f, loaded.mass_from_density);
        if (k + 1 == request.outputs.size()) {
            loaded = CgStep{};  // its memory is the trees' to reuse
        }
        Stopwatch clock;
        grid::write_vdb(file, grids, metadata);
        f.write_seconds = clock.lap();
        out.push_back(std::move(f));
    }
    return out;
}

}  // namespace granary::continuum
