#pragma once
// Which row of a chunk each particle is, assigned step by step as the chunk's steps arrive: the
// particles of the chunk's first step take the first rows in the Morton order of their
// positions (so that consecutive rows, a brick, are close in space), and the particles that
// first appear at a later step take the next rows, in the Morton order of their positions
// there. A row once given never moves, so a step's blocks can be written as soon as it is read.

#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

namespace granary::store {

/// Marks "no particle" in per-particle tables.
inline constexpr std::uint32_t kNoRow = 0xffffffffu;

/// The ID index of a chunk: its IDs ascending, with their rows.
struct SortedIds {
    std::vector<std::uint64_t> ids;
    std::vector<std::uint32_t> rows;
};

class ChunkRowMap {
  public:
    /// The row of each particle of the chunk's next step (`ids`, positions x y z interleaved)
    /// into `rows` (its capacity reused), giving new rows to particles not seen before in the
    /// chunk. Throws ValueError naming the step and `time` when the step lists an ID twice, or
    /// when the chunk would hold 2^32 - 1 particles or more.
    void add_step(std::span<const std::uint64_t> ids, std::span<const float> xyz, double time,
                  std::vector<std::uint32_t>& rows);

    [[nodiscard]] std::size_t rows() const { return row_ids_.size(); }
    [[nodiscard]] std::size_t steps() const { return steps_; }
    /// The ID of each row.
    [[nodiscard]] const std::vector<std::uint64_t>& row_ids() const { return row_ids_; }
    /// The chunk's IDs ascending and their rows.
    [[nodiscard]] SortedIds sorted() const;

  private:
    [[nodiscard]] std::uint32_t find(std::uint64_t id) const;
    void reserve_range(std::span<const std::uint64_t> ids);
    void add_rows(std::span<const std::uint64_t> ids, std::span<const float> xyz,
                  std::vector<std::uint32_t>& rows, double time);

    // IDs that are nearly dense (as solvers number particles) map through a table over their
    // range; others through a hash map.
    std::uint64_t base_ = 0;
    std::vector<std::uint32_t> table_;
    bool dense_ = true;
    std::unordered_map<std::uint64_t, std::uint32_t> sparse_;
    std::vector<std::uint64_t> row_ids_;
    std::vector<std::uint32_t> claim_;  // per row: the particle of the step that claimed it
    std::size_t steps_ = 0;
};

}  // namespace granary::store
