#pragma once
// Writes EnSight variable files: per measured node (particles; EnSight 6 style in both dialects,
// vectors interleaved, ensight-format.md §6.2) and per node of the model parts (§7).

#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

#include "formats/ensight/ensight_data.h"

namespace granary::ensight {

/// Writes one step of a `scalar|vector per measured node` variable. `values` holds
/// `components` (1 or 3) interleaved values per particle, in the measured file's order.
void write_measured_variable(const std::filesystem::path& path, std::span<const float> values,
                             int components, const WriteOptions& options,
                             std::string_view description);

/// Writes one step of a `scalar|vector per node` variable for `parts`. `values[i]` holds the
/// interleaved values of part i's nodes (`components` per node).
void write_node_variable(const std::filesystem::path& path, std::span<const Part> parts,
                         const std::vector<std::vector<float>>& values, int components,
                         const WriteOptions& options, std::string_view description);

}  // namespace granary::ensight
