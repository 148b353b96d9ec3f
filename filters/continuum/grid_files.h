#pragma once
// `granary grid` without its command line: coarse-grains steps of a store (one step, or a time
// window around it) and writes one .vdb per output step with the grids and the file metadata
// that says how they were made (docs/continuum.md, "Files").

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "filters/continuum/coarse_grain.h"
#include "formats/store/store_reader.h"

namespace granary::continuum {

struct GridRunRequest {
    /// (output step, file) pairs, in order.
    std::vector<std::pair<std::size_t, std::string>> outputs;
    std::vector<FieldRequest> fields;
    CoarseGrainSettings settings;
    std::size_t time_window = 1;  ///< steps averaged around each output step
    double particle_density = 2500.0;
    /// Fluid parts (names or numbers) resampled onto grids `fluid_<variable>` of each file.
    std::vector<std::string> fluid_parts;
};

struct GridFileSummary {
    std::size_t step = 0;
    double time = 0.0;
    std::string file;
    std::size_t first_step = 0;  ///< of the time window
    std::size_t last_step = 0;
    std::uint64_t particles = 0;  ///< read, over the window
    std::uint64_t active_voxels = 0;
    std::size_t leaves = 0;
    std::vector<std::string> grids;
    /// Seconds spent reading the store, coarse-graining (and resampling fluids), writing.
    double read_seconds = 0.0;
    double compute_seconds = 0.0;
    double write_seconds = 0.0;
};

/// The default kernel width of a store: half the median particle diameter at `step`.
double default_width(const store::Store& store, std::size_t step);

/// Writes every output of `request`; `on_step` is called after each step coarse-grained (for a
/// progress bar). Throws ValueError / IoError naming the step or file.
std::vector<GridFileSummary> write_grid_files(const store::Store& store,
                                              const GridRunRequest& request,
                                              const std::function<void()>& on_step);

}  // namespace granary::continuum
