#pragma once
// The particle columns of one brick of a chunk, decoded step after step. A predicted block
// (predicted_codec.h) decodes only from the same brick's values at the step before, so this
// keeps the last step it decoded of each column (and the one before, which a position's
// trapezoid needs of the velocity): reading a chunk's steps in order decodes every block once;
// a step read out of order decodes from the chunk's first step.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "formats/store/chunk_file.h"
#include "formats/store/manifest.h"

namespace granary::store {

class BrickColumns {
  public:
    /// Brick `brick` of `chunk`, which holds `rows` rows; `attributes` are the manifest's.
    /// The references must outlive this.
    BrickColumns(const ChunkReader& chunk, const std::vector<AttributeInfo>& attributes,
                 std::uint32_t brick, std::size_t rows);

    /// Attribute `a`'s values (rows × components) at `step` of the chunk. Valid until the next
    /// call. Throws FormatError for a missing, damaged or inconsistent block.
    [[nodiscard]] std::span<const float> at(std::size_t a, std::uint32_t step);
    /// Frees every column's values: the next at() decodes from the chunk's first step.
    void release();

  private:
    struct Column {
        std::int64_t step = -1;         // the step `now` holds; -1 none
        std::vector<float> now;         // values at `step`
        std::vector<float> before;      // values at `step` - 1 (when step > 0)
        std::vector<float> next;        // the step being decoded (freed after)
        std::vector<std::byte> stored;  // its stored bytes (each column its own: a position's
                                        // decode reads the velocity's first)
    };
    void advance(std::size_t a);
    [[nodiscard]] const BlockEntry& block(std::size_t a, std::uint32_t step) const;
    [[nodiscard]] Prediction prediction_for(std::size_t a, std::uint32_t step,
                                            const PredictedHeader& header, std::uint64_t offset);

    const ChunkReader& chunk_;
    const std::vector<AttributeInfo>& attributes_;
    std::uint32_t brick_;
    std::size_t rows_;
    std::vector<Column> columns_;
};

/// Whether any block of `chunk` is predicted (else every block decodes alone).
[[nodiscard]] bool has_predicted_blocks(const ChunkReader& chunk);

}  // namespace granary::store
