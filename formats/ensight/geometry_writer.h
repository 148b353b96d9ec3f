#pragma once
// Writes EnSight geometry files (model parts) and measured (particle) geometry files in either
// dialect and every encoding. Layouts: ensight-format.md §3 (EnSight 6), §4 (Gold), §6.1
// (measured).

#include <filesystem>
#include <span>
#include <string_view>

#include "formats/ensight/ensight_data.h"

namespace granary::ensight {

/// Writes the model geometry of one step. Throws ValueError on inconsistent parts (ids missing
/// when given, connectivity outside the part's nodes) and IoError on I/O failure.
void write_geometry(const std::filesystem::path& path, std::span<const Part> parts,
                    const WriteOptions& options, std::string_view description);

/// Writes the measured particles of one step (the same layout in EnSight 6 and Gold).
void write_measured_geometry(const std::filesystem::path& path, const MeasuredParticles& particles,
                             const WriteOptions& options, std::string_view description);

/// Checks that `parts` can be written with `options`; throws ValueError naming the problem.
void validate_parts(std::span<const Part> parts, const WriteOptions& options);

}  // namespace granary::ensight
