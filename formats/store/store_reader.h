#pragma once
// Reads a store: any step (chosen attributes, optionally only the particles in a box, reading
// only the bricks the box touches), the trajectories of chosen particles (reading only the ID
// index blocks and bricks that hold them, or with tracks one small frame per particle and
// chunk), and the parts at a step. Everything read is checked
// against its checksum; a damaged block is named (chunk file, step, column) and the other
// steps stay readable.

#include <array>
#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "formats/store/chunk_file.h"
#include "formats/store/manifest.h"
#include "formats/store/step_content.h"
#include "formats/store/trajectories.h"

namespace granary::store {

/// min x y z, max x y z.
using Box = std::array<double, 6>;

class Store {
  public:
    static constexpr std::size_t kOpenChunks = 32;

    /// Opens the store at `path`: reads and checks the manifest. Chunks are opened when first
    /// needed.
    static Store open(const std::filesystem::path& path);

    Store(Store&&) noexcept;
    Store& operator=(Store&&) noexcept;
    ~Store();

    [[nodiscard]] const Manifest& manifest() const { return manifest_; }
    [[nodiscard]] const std::filesystem::path& path() const { return path_; }
    [[nodiscard]] std::size_t step_count() const { return manifest_.steps.size(); }
    /// The attributes after position (all of them when `names` is empty); throws ValueError
    /// naming the valid ones for an unknown name.
    [[nodiscard]] std::vector<std::string> attribute_names(
        const std::vector<std::string>& names) const;

    /// The particles of `step` in the store's row order, with `attributes` (names; see
    /// attribute_names). With `box`, only the particles inside it, and only bricks whose bounds
    /// meet it are read.
    [[nodiscard]] ParticleStep read_step(std::size_t step,
                                         const std::vector<std::string>& attributes = {},
                                         const std::optional<Box>& box = std::nullopt) const;
    /// The same into `out`, whose arrays are reused: a loop over steps of similar size neither
    /// allocates nor zero-fills them.
    void read_step_into(std::size_t step, const std::vector<std::string>& attributes,
                        const std::optional<Box>& box, ParticleStep& out) const;
    /// Trajectories of `ids` (any order, duplicates ignored) over steps [first, last].
    [[nodiscard]] Trajectories read_trajectories(std::span<const std::uint64_t> ids,
                                                 std::size_t first, std::size_t last,
                                                 const std::vector<std::string>& attributes) const;
    /// Every distinct particle ID present in steps [first, last], ascending.
    [[nodiscard]] std::vector<std::uint64_t> particle_ids(std::size_t first,
                                                          std::size_t last) const;
    /// Drops the columns kept decoded for a later read of the same chunk (a predicted chunk's
    /// steps decode one from the other): their memory goes back to the heap for other work,
    /// and a later read of the chunk decodes again from its first step.
    void release_decoded() const;
    /// Whether read_step_into keeps a predicted chunk's decoded columns for a later read of the
    /// same chunk (the default: a chunk's steps read in order decode each block once). Off, a
    /// read drops each brick's columns as soon as it has taken them, so a one-off read holds
    /// one brick's decoding per thread instead of the whole chunk's.
    void keep_decoded(bool keep) const;
    /// The parts at `step` (coordinates, elements, variables), empty without parts.
    [[nodiscard]] std::vector<PartStep> read_parts(std::size_t step) const;

  private:
    struct ChunkIndex;
    struct ColumnCache;
    struct StepRead;
    struct BrickPiece;
    Store() = default;
    /// The reader of chunk `number`; at most kOpenChunks stay open (one descriptor each).
    [[nodiscard]] std::shared_ptr<const ChunkReader> chunk(std::size_t number) const;
    [[nodiscard]] std::shared_ptr<const ChunkIndex> row_ids(std::size_t number) const;
    [[nodiscard]] const BlockEntry& entry(const ChunkReader& c, const BlockKey& key,
                                          std::size_t step) const;
    /// The decoded columns of chunk `number` (predicted blocks decode from the step before):
    /// kept for the chunk read last, so that reading its steps in order decodes each block once.
    [[nodiscard]] std::shared_ptr<ColumnCache> column_cache(
        std::size_t number, const std::shared_ptr<const ChunkReader>& reader) const;
    /// What reading `step` needs of its chunk (its bricks, the columns `names` and position).
    [[nodiscard]] StepRead plan_step_read(std::size_t step, const std::vector<std::string>& names,
                                          const std::optional<Box>& box) const;
    /// Every row of the step: each block decodes straight into `p`.
    void read_every_row(const StepRead& r, ParticleStep& p) const;
    /// The rows present (and inside `box`) of the chosen bricks, gathered into `p`.
    void read_chosen_rows(const StepRead& r, const std::optional<Box>& box, ParticleStep& p) const;
    /// Brick `b`'s rows present (and inside `box`) and their values.
    [[nodiscard]] BrickPiece read_piece(const StepRead& r, std::size_t b,
                                        const std::optional<Box>& box) const;
    /// Column `attribute` (manifest index) of brick `brick` at step `step` of the cache's chunk
    /// into `out` (the brick's values): only the tuples of `rows` (ascending) when given.
    void read_column(ColumnCache& cache, std::size_t attribute, std::uint32_t step,
                     std::uint32_t brick, std::span<float> out,
                     std::span<const std::uint32_t> rows = {}) const;

    std::filesystem::path path_;
    Manifest manifest_;
    mutable std::mutex mutex_;
    // Open chunk readers, most recently used last.
    mutable std::vector<std::pair<std::size_t, std::shared_ptr<const ChunkReader>>> chunks_;
    mutable std::pair<std::size_t, std::shared_ptr<const ChunkIndex>> last_index_;
    mutable std::shared_ptr<ColumnCache> last_columns_;
    mutable std::atomic<bool> keep_decoded_{true};
};

}  // namespace granary::store
