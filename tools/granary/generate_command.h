#pragma once
// `granary generate`: writes a sample DEM run as EnSight into a folder, atomically.

#include <cstdint>
#include <filesystem>
#include <string>

#include "tools/generate/run_writer.h"

namespace granary::cli {

/// Everything `generate` is told on the command line.
struct GenerateRequest {
    std::string case_name;
    std::filesystem::path out_dir;
    std::int64_t particles = 0;
    generate::RunOptions run;
    bool force = false;
    bool json = false;
};

/// Builds the case and writes it into a staging folder put in place as `out_dir` when complete.
generate::RunSummary run_generate(const GenerateRequest& request);

/// Prints `summary` for people, or as JSON.
void print_summary(const generate::RunSummary& summary, const GenerateRequest& request);

}  // namespace granary::cli
