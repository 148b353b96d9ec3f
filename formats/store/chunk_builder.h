#pragma once
// Turns a run of consecutive steps into one chunk file: rows are the distinct particles of the
// chunk in a spatial (Morton) order at their first step, so that bricks of consecutive rows are
// compact in space; every column is cut into bricks, encoded in parallel and checksummed.

#include <filesystem>
#include <vector>

#include "formats/store/manifest.h"
#include "formats/store/step_content.h"

namespace granary::store {

struct ChunkLayout {
    std::uint32_t brick_rows = 4096;
    std::vector<AttributeInfo> attributes;  ///< [0] is position
    std::vector<PartVariableInfo> part_variables;
    int zstd_level = 1;
    /// Also write the particle-major copy for trajectories (track_frames.h).
    bool tracks = false;
};

struct BuiltChunk {
    ChunkInfo info;
    /// particles, bounds and index of each step (chunk and topology are the writer's to set).
    std::vector<StepInfo> steps;
    /// Per attribute, per component: min and max over the chunk (NaN values left out).
    std::vector<std::vector<double>> min;
    std::vector<std::vector<double>> max;
    /// The smallest and largest particle ID of the chunk (0 when it has none).
    std::uint64_t id_min = 0;
    std::uint64_t id_max = 0;
    /// For each step whose elements were stored: the parts as stored (else empty).
    std::vector<std::vector<PartInfo>> topology_parts;
};

/// Writes `steps` to `file` (temporary name, then committed). `topology_here[i]`: step i's part
/// elements are stored (its topology differs from the previous step's). Throws ValueError for
/// inconsistent input (duplicate IDs in a step, attribute sizes that do not match the count).
BuiltChunk write_chunk(const std::filesystem::path& file, const ChunkLayout& layout,
                       const std::vector<StepContent>& steps,
                       const std::vector<bool>& topology_here);

/// The block name of element array `array` ("connectivity", "counts", "face_counts") of element
/// block `block` of type `type`.
std::string element_block_name(std::size_t block, const std::string& type,
                               const std::string& array);

}  // namespace granary::store
