#pragma once
// Writes a store: a new one in a hidden staging folder that finish() puts in place, or more
// steps appended to an existing one, whose manifest is replaced after each new chunk so that a
// kill at any moment leaves the store as it was after the last complete chunk. A writer of an
// existing store (an append, a replacement) holds the store's lock file throughout, so that two
// never interleave their chunks and manifests.

#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "core/file_lock.h"
#include "core/staged_directory.h"
#include "formats/store/chunk_builder.h"
#include "formats/store/manifest.h"

namespace granary::store {

struct StoreOptions {
    std::uint32_t brick_rows = 4096;
    std::uint32_t steps_per_chunk = 16;
    int zstd_level = 1;
    /// Codec of the particle columns other than position: lz4 loads fast (runs where values
    /// repeat), shuffle_zstd is smaller, raw fastest.
    Codec column_codec = Codec::lz4;
    /// Codec of the positions, which every read needs (steps, boxes, trajectories, pictures):
    /// raw by default, read without decoding. LZ4 halves lattice-like positions but decodes them
    /// at about 2 GB/s, 5x slower than a copy; measured DEM positions rarely give it the quarter
    /// it must save anyway.
    Codec position_codec = Codec::raw;
    /// Also write tracks: a particle-major copy of the particle columns with small checksummed
    /// frames, so trajectories of scattered particles read a few kB per particle and chunk
    /// instead of a block of every brick (costs about the raw size of the columns once more).
    bool tracks = false;
    /// How particle columns after a chunk's first step are coded from the step before
    /// (predicted_codec.h): predicted_pack (fast), predicted_zstd (compact), raw (not at all:
    /// every block decodes alone).
    Codec predicted_codec = Codec::predicted_pack;
    /// The ID index compressed (zstd) instead of raw: 20 bytes a row and chunk fewer, a slower
    /// first read of each chunk.
    bool compact_index = false;
    /// Positions stored to within this absolute error (lossy; 0: exact, the default). Each
    /// brick's positions are rounded to multiples of a quantum just under twice it.
    double position_precision = 0.0;
};

/// The lock file inside a store, held by whichever process writes it.
inline constexpr char kLockName[] = "write.lock";

/// What a writer does when another process holds the store's lock.
enum class WhenLocked {
    fail,  ///< throw IoError at once, naming the process that holds it
    wait,  ///< wait until that process is done
};

class StoreWriter {
  public:
    /// A new store at `path`; `header` gives source, IDs, attributes (position first) and part
    /// variables. Throws ValueError if `path` exists and `replace` is false; when replacing an
    /// existing store, holds its lock until done.
    StoreWriter(std::filesystem::path path, Manifest header, const StoreOptions& options,
                bool replace, WhenLocked when_locked = WhenLocked::fail);
    /// More steps for the store at `path`, holding its lock while the writer lives. Removes
    /// what killed writers left: staging beside the store and temporaries inside it whose
    /// process is gone, and chunk files the manifest does not list.
    static StoreWriter append(const std::filesystem::path& path,
                              WhenLocked when_locked = WhenLocked::fail);

    StoreWriter(StoreWriter&&) noexcept;
    StoreWriter& operator=(StoreWriter&&) noexcept;
    ~StoreWriter();

    [[nodiscard]] const Manifest& manifest() const { return manifest_; }
    /// The number of the next chunk and the first step it will hold.
    [[nodiscard]] std::size_t next_chunk() const { return manifest_.chunks.size(); }
    [[nodiscard]] std::size_t next_step() const { return manifest_.steps.size(); }

    /// Writes chunk `number` (any number ≥ next_chunk(); may run in parallel for different
    /// numbers). Nothing is listed until commit().
    [[nodiscard]] BuiltChunk build(std::size_t number, const std::vector<StepContent>& steps,
                                   const std::vector<bool>& topology_here) const;
    /// The same, step by step: a builder for chunk `number`, to add() steps to and give back
    /// to finish_chunk(); what commit() then lists.
    [[nodiscard]] ChunkBuilder start_chunk(std::size_t number) const;
    [[nodiscard]] BuiltChunk finish_chunk(std::size_t number, ChunkBuilder builder) const;
    /// Lists a built chunk; chunks must be committed in order. In append mode the manifest is
    /// replaced on disk at once.
    void commit(BuiltChunk chunk);
    /// Positions are predicted with `attribute` (a float32 × 3 velocity) at both steps; without
    /// it, from the previous position alone. Throws ValueError for an attribute the store does
    /// not have as 3 components.
    void predict_positions_from(const std::string& attribute);
    /// Records what the tracker did (IDs from --ids track).
    void set_tracking_stats(std::uint64_t linked, std::uint64_t ambiguous, std::uint64_t born,
                            std::uint64_t ended, double expected_wrong);
    /// Writes the manifest; a new store is put in place.
    void finish();

  private:
    StoreWriter() = default;
    [[nodiscard]] std::filesystem::path folder() const;

    std::filesystem::path path_;
    std::optional<FileLock> lock_;  // first: released after everything else is done
    std::unique_ptr<StagedDirectory> staged_;
    Manifest manifest_;
    // How chunks are coded: not in the manifest (each block records its codec), so an append
    // uses the defaults.
    int zstd_level_ = 1;
    Codec predicted_codec_ = Codec::predicted_pack;
    bool compact_index_ = false;
    std::optional<std::size_t> velocity_attribute_;
    bool appending_ = false;
};

/// The file name of chunk `number`, relative to the store.
[[nodiscard]] std::string chunk_file_name(std::size_t number);

}  // namespace granary::store
