#pragma once
// Writes a DemCase as an EnSight run: one case file, geometry (per step when surfaces move),
// measured particles and their variables per step, and per-node fields.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "formats/ensight/ensight_data.h"
#include "tools/generate/dem_case.h"

namespace granary::generate {

/// How to write a run.
struct RunOptions {
    ensight::WriteOptions write;
    int steps = 50;
    /// Time step in s; 0 means the case's default.
    double dt = 0.0;
    /// Write particles in a different order every step, as parallel solvers do.
    bool shuffle = false;
    /// When false the measured ids are 1..n in file order each step, which identify nothing.
    bool particle_ids = true;
    /// Seeds the shuffle.
    std::uint64_t seed = 1;
    bool progress = true;
};

/// What was written, for summaries and tests.
struct RunSummary {
    struct PartInfo {
        int number;
        std::string name;
        std::string element_type;
        std::size_t nodes;
        std::size_t elements;
        bool moving;
    };
    std::string case_name;
    std::string description;
    std::filesystem::path case_file;  ///< relative to the output folder
    std::vector<double> times;
    std::vector<std::size_t> particle_counts;
    std::vector<PartInfo> parts;
    std::vector<std::string> variables;
    std::uint64_t bytes = 0;
    std::size_t files = 0;
    double seconds = 0.0;
};

/// Writes the run into the existing folder `out_dir`; throws ValueError for bad options.
RunSummary write_run(const DemCase& c, const std::filesystem::path& out_dir,
                     const RunOptions& options);

/// The order in which step `step` writes its particles (identity unless shuffling).
std::vector<std::size_t> write_order(std::size_t count, int step, const RunOptions& options);

/// Node id of local node `index` of part `part_number` (unique over the whole model).
std::int32_t node_id(int part_number, std::size_t index);
/// Element id of local element `index` of part `part_number`.
std::int32_t element_id(int part_number, std::size_t index);

}  // namespace granary::generate
