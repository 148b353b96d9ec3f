#pragma once
// How a column block's bytes are stored in a chunk file: the value types a column can hold and
// the lossless codecs, chosen per block (docs/store-format.md §Codecs).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace granary::store {

enum class ValueType : std::uint8_t {
    float32 = 0,
    float64 = 1,
    int32 = 2,
    uint32 = 3,
    int64 = 4,
    uint64 = 5,
    uint8 = 6,
};

enum class Codec : std::uint8_t {
    /// The bytes as they are: the only codec that lets a reader take single rows without
    /// decoding the block.
    raw = 0,
    /// Byte shuffle (byte k of every value together) then zstd: floats whose sign and exponent
    /// bytes repeat compress well.
    shuffle_zstd = 1,
    /// Integer differences of successive values, then shuffle and zstd: sorted IDs.
    delta_shuffle_zstd = 2,
    /// Every value the same: stored once.
    constant = 3,
    /// LZ4 on the bytes as they are: less compact than zstd, several times faster to decode,
    /// straight into the output (the default for particle columns, which every step load
    /// decodes).
    lz4 = 4,
    /// Runs of equal tuples (a row's `components` values): a 32-bit count then the tuple, per
    /// run. For columns that take few distinct values in long runs (material, a spin that is
    /// zero for most particles), which LZ4 squeezes as well but decodes slowly: its matches are
    /// as short as the tuple. Decoding is a fill per run.
    runs = 5,
    /// float32 columns at a chunk's later steps: the residual against a prediction from the
    /// step before, bit-packed in groups of 32 per component (predicted_codec.h). Fast both
    /// ways; a block needs the one before it decoded.
    predicted_pack = 6,
    /// The same residuals byte-shuffled and zstd-compressed: smaller, slower (--compact).
    predicted_zstd = 7,
    /// Positions rounded to multiples of a quantum (convert --position-precision, lossy within
    /// a stated bound): the multiples' differences from the prediction's, bit-packed.
    quantized = 8,
};

/// Codecs whose blocks are decoded with a prediction (predicted_codec.h).
[[nodiscard]] constexpr bool is_predicted(Codec c) {
    return c == Codec::predicted_pack || c == Codec::predicted_zstd || c == Codec::quantized;
}

[[nodiscard]] std::size_t value_size(ValueType type);
[[nodiscard]] std::string_view value_type_name(ValueType type);
[[nodiscard]] std::optional<ValueType> value_type_from_name(std::string_view name);
[[nodiscard]] std::string_view codec_name(Codec codec);
[[nodiscard]] std::optional<Codec> codec_from_name(std::string_view name);

struct EncodedBlock {
    Codec codec = Codec::raw;
    std::vector<std::byte> bytes;
    /// For a raw block, the input itself (not copied): it must outlive the block.
    std::span<const std::byte> borrowed;

    [[nodiscard]] std::span<const std::byte> stored() const {
        return codec == Codec::raw ? borrowed : std::span<const std::byte>(bytes);
    }
};

/// Encodes `raw` (whole tuples of `components` values of `element_size` bytes, 1 to 8) with
/// `preferred`, or with `constant` when every value is the same, `runs` when LZ4 is asked for
/// and runs of equal tuples make the block at most an eighth of its size, or `raw` when the
/// codec saves less than 10 % (zstd) or 25 % (LZ4, whose point is load speed). `level` is
/// zstd's. A raw result borrows `raw` instead of copying it. Predicted codecs are
/// encode_predicted's (predicted_codec.h).
[[nodiscard]] EncodedBlock encode_block(std::span<const std::byte> raw, std::size_t element_size,
                                        Codec preferred, int level = 1, std::size_t components = 1);

/// Byte shuffle then zstd at `level`: the stored bytes of a shuffle-zstd block, and the body
/// of a predicted-zstd one.
[[nodiscard]] std::vector<std::byte> shuffle_zstd_bytes(std::span<const std::byte> raw,
                                                        std::size_t element_size, int level);
/// The inverse: exactly `out.size()` bytes or ValueError.
void unshuffle_zstd_bytes(std::span<const std::byte> stored, std::span<std::byte> out,
                          std::size_t element_size);

/// Decodes `stored` into `out`, whose size is the block's raw size. Throws ValueError when the
/// bytes do not decode to exactly that size (a corrupt block whose checksum still matched, or a
/// reader bug: never silently short), and for predicted codecs, which need decode_predicted.
void decode_block(Codec codec, std::span<const std::byte> stored, std::span<std::byte> out,
                  std::size_t element_size, std::size_t components = 1);

/// Decodes only the first `out.size()` bytes of a block of `raw_size` bytes (whole tuples):
/// LZ4 stops early and runs stop filling, so a reader wanting rows near a block's start does
/// not decode the rest. Throws ValueError as decode_block does.
void decode_block_prefix(Codec codec, std::span<const std::byte> stored, std::span<std::byte> out,
                         std::size_t raw_size, std::size_t element_size,
                         std::size_t components = 1);

/// Decodes the tuples of `rows` (ascending tuple indices) of a block of `raw_size` bytes into
/// their places in `out` (the block's layout, at least up to the last row); other places are
/// left as they are. Raw, constant and runs blocks write only those tuples; LZ4 and zstd decode
/// the prefix up to the last row.
void decode_block_rows(Codec codec, std::span<const std::byte> stored, std::span<std::byte> out,
                       std::size_t raw_size, std::size_t element_size, std::size_t components,
                       std::span<const std::uint32_t> rows);

/// XXH3 64-bit hash (seed 0) of `bytes`: the checksum of every block, directory and header.
[[nodiscard]] std::uint64_t checksum(std::span<const std::byte> bytes);

/// The checksum of bytes given in pieces: equal to checksum() of them all at once.
class StreamingChecksum {
  public:
    StreamingChecksum();
    ~StreamingChecksum();
    StreamingChecksum(const StreamingChecksum&) = delete;
    StreamingChecksum& operator=(const StreamingChecksum&) = delete;
    void update(std::span<const std::byte> bytes);
    [[nodiscard]] std::uint64_t digest() const;

  private:
    void* state_;  // XXH3_state_t, kept out of this header
};

}  // namespace granary::store
