#pragma once
// Turns a run of consecutive steps into one chunk file: rows are the distinct particles of the
// chunk in a spatial (Morton) order at their first step, so that bricks of consecutive rows are
// compact in space; every column is cut into bricks, encoded in parallel and checksummed.

#include <filesystem>
#include <memory>
#include <optional>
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
    /// How particle columns after a chunk's first step are predicted from the step before:
    /// predicted_pack, predicted_zstd, or raw for not at all (every block stands alone).
    Codec predicted_codec = Codec::predicted_pack;
    /// The attribute whose values at both steps predict positions (trapezoid rule), if any.
    std::optional<std::size_t> velocity_attribute;
    /// The ID index (sorted IDs, their rows, the row IDs) compressed with zstd instead of raw.
    bool compact_index = false;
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

/// Builds one chunk file from its steps as they arrive: each step's blocks are encoded and
/// written when it is added (all but the last, partly filled brick of the rows known so far,
/// which a particle appearing later may still join), so that reading the next step overlaps
/// with writing this one and memory holds two steps, not the chunk (unless it has tracks).
class ChunkBuilder {
  public:
    /// Writes to `file` (a temporary name, committed by finish()).
    ChunkBuilder(std::filesystem::path file, ChunkLayout layout);
    ChunkBuilder(ChunkBuilder&&) noexcept;
    ChunkBuilder& operator=(ChunkBuilder&&) noexcept;
    ~ChunkBuilder();

    /// The chunk's next step; `topology_here`: its part elements are stored (they differ from
    /// the previous step's). Throws ValueError for inconsistent input (an ID listed twice,
    /// attribute sizes that do not match the count).
    void add(const StepContent& step, bool topology_here);
    [[nodiscard]] std::size_t steps() const;
    /// Writes what is left (the ID index, the last bricks, each step's spatial index) and
    /// commits the file. A builder without steps is a ValueError.
    BuiltChunk finish();

  private:
    struct State;
    std::unique_ptr<State> state_;
};

/// The block name of element array `array` ("connectivity", "counts", "face_counts") of element
/// block `block` of type `type`.
std::string element_block_name(std::size_t block, const std::string& type,
                               const std::string& array);

}  // namespace granary::store
