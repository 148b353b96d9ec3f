#pragma once
// Blocks of a chunk waiting to be encoded: encoded in parallel, then appended in order.

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "formats/store/chunk_file.h"
#include "formats/store/predicted_codec.h"

namespace granary::store {

struct BlockJob {
    BlockKey key;
    ValueType type = ValueType::float32;
    std::uint8_t components = 1;
    std::span<const std::byte> raw;  ///< must stay valid until the job is written
    Codec codec = Codec::raw;        ///< preferred when not predicted
    /// For a column at a chunk's later step: what it is predicted from, and with which codec.
    std::optional<Prediction> prediction = std::nullopt;
    Codec predicted_codec = Codec::raw;
    /// Positions of a store with --position-precision: the quantum they were rounded to.
    double quantum = 0.0;
    EncodedBlock encoded = {};
};

/// Encodes `jobs` in parallel, appends them to `writer` in order and clears the list.
void encode_and_write(std::vector<BlockJob>& jobs, ChunkWriter& writer, int zstd_level);

template <typename T>
std::span<const std::byte> bytes_of(const std::vector<T>& v, std::size_t first = 0,
                                    std::size_t count = std::numeric_limits<std::size_t>::max()) {
    count = std::min(count, v.size() - first);
    return std::as_bytes(std::span<const T>(v.data() + first, count));
}

template <typename T>
BlockJob plain_job(BlockKey key, ValueType type, std::size_t components,
                   const std::vector<T>& values, Codec codec) {
    return {std::move(key), type, static_cast<std::uint8_t>(components), bytes_of(values), codec};
}

}  // namespace granary::store
