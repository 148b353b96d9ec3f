#pragma once
// A chunk file: a 64-byte header, blocks back to back, and a directory at the end naming every
// block (what it holds, codec, sizes, checksum). Written as a StagedFile, committed under its
// name when complete; read block by block, each checked against its checksum before it is
// decoded (docs/store-format.md §Chunk files).

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/staged_file.h"
#include "formats/store/block_codec.h"
#include "formats/store/predicted_codec.h"

namespace granary::store {

inline constexpr char kChunkMagic[8] = {'G', 'R', 'A', 'N', 'C', 'H', 'N', 'K'};
inline constexpr std::uint32_t kChunkFormatVersion = 4;
/// Versions 2 (before tracks) and 3 (before predicted and quantized blocks) read as they are.
inline constexpr std::uint32_t kOldestChunkFormatVersion = 2;
inline constexpr std::size_t kChunkHeaderSize = 64;

/// What a block holds.
enum class BlockKind : std::uint16_t {
    sorted_ids = 1,        ///< chunk-wide: the chunk's particle IDs, ascending (uint64)
    sorted_rows = 2,       ///< chunk-wide: the row of each sorted ID (uint32)
    presence = 3,          ///< per step: 1 per row present, 0 absent (uint8); only if some absent
    brick_bounds = 4,      ///< per step: min x y z, max x y z of each brick (float32 × 6)
    brick_counts = 5,      ///< per step: particles present in each brick (uint32)
    column = 6,            ///< per step and brick: an attribute's values (name: the attribute)
    part_coordinates = 7,  ///< per step and part: x y z per node (float32 × 3)
    part_node_values = 8,  ///< per step and part: a node variable (name: the variable)
    part_element_values = 9,  ///< per step and part: an element variable (name: the variable)
    part_elements = 10,       ///< topology: a part's element block (name: "<block>/<type>/<array>")
    id_fences = 11,           ///< chunk-wide: the first ID of each sorted_ids block (uint64)
    row_ids = 12,             ///< chunk-wide, per brick: the ID of each row (uint64)
    track_fences = 13,        ///< chunk-wide: the first ID of each track frame (uint64)
    tracks = 14,  ///< chunk-wide: particle-major frames with their own checksums (track_frames.h)
};

[[nodiscard]] std::string_view block_kind_name(BlockKind kind);

/// A block's identity within its chunk: `step` is the step's index within the chunk (0 for
/// chunk-wide blocks), `index` the brick or part.
struct BlockKey {
    BlockKind kind = BlockKind::column;
    std::uint32_t step = 0;
    std::uint32_t index = 0;
    std::string name;

    // NOLINTNEXTLINE(modernize-use-nullptr): clang-tidy 14 misreads the defaulted comparison
    friend auto operator<=>(const BlockKey&, const BlockKey&) = default;
};

struct BlockEntry {
    BlockKey key;
    Codec codec = Codec::raw;
    ValueType type = ValueType::float32;
    std::uint8_t components = 1;
    std::uint64_t offset = 0;
    std::uint64_t stored_size = 0;
    std::uint64_t raw_size = 0;
    std::uint64_t hash = 0;  ///< checksum of the stored bytes

    [[nodiscard]] std::uint64_t values() const { return raw_size / value_size(type); }
};

/// What the manifest records of a written chunk, so a reader can tell the file is the one the
/// manifest lists before trusting any of it.
struct ChunkSeal {
    std::uint64_t bytes = 0;
    std::uint64_t directory_hash = 0;
    std::uint64_t raw_bytes = 0;  ///< the blocks' decoded sizes together
};

/// Writes one chunk file. Blocks are appended in any order; finish() writes the directory and
/// header and commits the file (on disk, under its final name).
class ChunkWriter {
  public:
    explicit ChunkWriter(std::filesystem::path path);
    ~ChunkWriter();
    ChunkWriter(const ChunkWriter&) = delete;
    ChunkWriter& operator=(const ChunkWriter&) = delete;

    /// Appends an already encoded block (encode_block may run in parallel beforehand).
    void add(BlockKey key, ValueType type, std::uint8_t components, std::uint64_t raw_size,
             const EncodedBlock& block);
    /// Encodes and appends `values`.
    template <typename T>
    void add_values(const BlockKey& key, ValueType type, std::uint8_t components,
                    std::span<const T> values, Codec preferred) {
        const auto bytes = std::as_bytes(values);
        add(key, type, components, bytes.size(),
            encode_block(bytes, value_size(type), preferred, 1, components));
    }
    /// Appends a raw block of `size` bytes that `fill(offset, piece)` writes piece by piece
    /// (pieces of at most `piece_bytes`, in order), so that a large block never exists whole.
    void add_streamed(BlockKey key, ValueType type, std::uint8_t components, std::uint64_t size,
                      std::size_t piece_bytes,
                      const std::function<void(std::uint64_t, std::span<std::byte>)>& fill);
    ChunkSeal finish();

  private:
    std::filesystem::path path_;
    StagedFile file_;
    static constexpr std::uint64_t kWritebackBytes = std::uint64_t{32} << 20;
    std::uint64_t offset_ = kChunkHeaderSize;
    std::uint64_t written_back_ = 0;
    std::uint64_t raw_bytes_ = 0;
    std::vector<BlockEntry> entries_;
};

/// Reads blocks of one chunk file: whole blocks with pread (straight into the caller's array when
/// raw), parts of blocks (trajectory rows, ID lookups) from the file mapped into memory once it
/// has passed its checks. Chunk files are never rewritten in place (appends add new files), so
/// the mapping stays valid.
class ChunkReader {
  public:
    /// Opens `path` and checks its header and directory against `seal` (from the manifest):
    /// throws FormatError naming the file and what does not match.
    ChunkReader(std::filesystem::path path, const ChunkSeal& seal);
    ~ChunkReader();
    ChunkReader(const ChunkReader&) = delete;
    ChunkReader& operator=(const ChunkReader&) = delete;

    [[nodiscard]] const std::filesystem::path& path() const { return path_; }
    [[nodiscard]] const std::vector<BlockEntry>& entries() const { return entries_; }
    /// The entry for `key`, or nullptr.
    [[nodiscard]] const BlockEntry* find(const BlockKey& key) const;
    /// Reads, checks and decodes `entry` into `out` (entry.raw_size bytes). Throws FormatError
    /// naming the file, the byte offset and the block when the checksum does not match, or when
    /// the block is predicted (read_predicted, through BrickColumns).
    void read(const BlockEntry& entry, std::span<std::byte> out) const;
    /// The block's stored bytes read into `buffer` (pread) and checked against the checksum
    /// (the first time this reader reads the block).
    [[nodiscard]] std::span<const std::byte> read_stored(const BlockEntry& entry,
                                                         std::vector<std::byte>& buffer) const;
    /// The header of a predicted block's `stored` bytes: what it is predicted from.
    [[nodiscard]] PredictedHeader predicted_header_of(const BlockEntry& entry,
                                                      std::span<const std::byte> stored) const;
    /// Decodes a predicted block's `stored` bytes against `prediction` (what its header names,
    /// decoded by the caller) into `out` (entry.raw_size bytes).
    void read_predicted(const BlockEntry& entry, std::span<const std::byte> stored,
                        const Prediction& prediction, std::span<float> out) const;
    /// The first `out.size()` bytes of the block (whole tuples), decoding no further than needed.
    void read_prefix(const BlockEntry& entry, std::span<std::byte> out) const;
    /// The tuples of `rows` (ascending) into their places in `out` (see decode_block_rows).
    void read_rows(const BlockEntry& entry, std::span<std::byte> out,
                   std::span<const std::uint32_t> rows) const;
    /// Bytes [offset, offset + out.size()) of the block's stored bytes, by pread and unchecked:
    /// for blocks made of pieces that carry checksums of their own (tracks).
    void read_range(const BlockEntry& entry, std::uint64_t offset, std::span<std::byte> out) const;
    template <typename T>
    std::vector<T> read_values(const BlockEntry& entry) const {
        std::vector<T> v(entry.raw_size / sizeof(T));
        read(entry, std::as_writable_bytes(std::span<T>(v)));
        return v;
    }

    /// The block's stored bytes, checked against its checksum (FormatError otherwise) the first
    /// time this reader gives them out; later calls trust the check, as a file system verifies
    /// data on its way from the disk and not on every cache hit. Chunk files are never written
    /// in place, and verify_store opens readers of its own, so it hashes every block again.
    /// `entry` must be one of entries().
    [[nodiscard]] std::span<const std::byte> stored_bytes(const BlockEntry& entry) const;

  private:
    [[nodiscard]] std::size_t entry_index(const BlockEntry& entry) const;
    void read_checked(const BlockEntry& entry, std::size_t at, std::span<std::byte> stored) const;

    std::filesystem::path path_;
    int fd_ = -1;
    std::uint64_t size_ = 0;
    const std::byte* map_ = nullptr;
    std::vector<BlockEntry> entries_;  // sorted by key
    // Per entry: its checksum matched (set once, read by any thread).
    std::unique_ptr<std::atomic<bool>[]> verified_;
    // Column blocks by (name, step, brick), the lookups of every step load: a table instead of
    // a binary search with string comparisons.
    std::vector<std::string> column_names_;
    // 64-bit: a damaged directory may name step or brick 2^32 - 1, whose extent is 2^32.
    std::uint64_t column_steps_ = 0;
    std::uint64_t column_bricks_ = 0;
    std::vector<const BlockEntry*> column_table_;
};

/// Parses a directory (for the fuzzer and the reader): throws ValueError on malformed bytes.
std::vector<BlockEntry> parse_directory(std::span<const std::byte> bytes, std::uint64_t data_end);
/// Parses a chunk header: the directory's offset, size and hash.
struct ChunkHeader {
    std::uint64_t directory_offset = 0;
    std::uint64_t directory_size = 0;
    std::uint64_t directory_hash = 0;
};
ChunkHeader parse_header(std::span<const std::byte> bytes);

}  // namespace granary::store
