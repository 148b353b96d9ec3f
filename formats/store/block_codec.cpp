#include "formats/store/block_codec.h"

#include <fmt/format.h>
#include <lz4.h>
#include <xxhash.h>
#if defined(__x86_64__)
#include <xxh_x86dispatch.h>
#endif
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <new>

#include "core/error.h"

namespace granary::store {
namespace {

constexpr std::array<std::string_view, 7> kTypeNames = {"float32", "float64", "int32", "uint32",
                                                        "int64",   "uint64",  "uint8"};
constexpr std::array<std::string_view, 9> kCodecNames = {
    "raw",  "shuffle-zstd",   "delta-shuffle-zstd", "constant", "lz4",
    "runs", "predicted-pack", "predicted-zstd",     "quantized"};

// Byte k of value i goes to k * n + i. Fixed element sizes let the compiler unroll the inner
// loop; the shuffle runs over every byte a step loads.
template <std::size_t E>
void shuffle_fixed(const std::byte* in, std::byte* out, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t k = 0; k < E; ++k) {
            out[k * n + i] = in[i * E + k];
        }
    }
}

template <std::size_t E>
void unshuffle_fixed(const std::byte* in, std::byte* out, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t k = 0; k < E; ++k) {
            out[i * E + k] = in[k * n + i];
        }
    }
}

void byte_shuffle(std::span<const std::byte> in, std::span<std::byte> out, std::size_t element) {
    const std::size_t n = in.size() / element;
    switch (element) {
        case 1:
            std::memcpy(out.data(), in.data(), n);
            return;
        case 4:
            shuffle_fixed<4>(in.data(), out.data(), n);
            return;
        case 8:
            shuffle_fixed<8>(in.data(), out.data(), n);
            return;
        default:
            for (std::size_t i = 0; i < n; ++i) {
                for (std::size_t k = 0; k < element; ++k) {
                    out[k * n + i] = in[i * element + k];
                }
            }
    }
}

void byte_unshuffle(std::span<const std::byte> in, std::span<std::byte> out, std::size_t element) {
    const std::size_t n = in.size() / element;
    switch (element) {
        case 1:
            std::memcpy(out.data(), in.data(), n);
            return;
        case 4:
            unshuffle_fixed<4>(in.data(), out.data(), n);
            return;
        case 8:
            unshuffle_fixed<8>(in.data(), out.data(), n);
            return;
        default:
            for (std::size_t k = 0; k < element; ++k) {
                for (std::size_t i = 0; i < n; ++i) {
                    out[i * element + k] = in[k * n + i];
                }
            }
    }
}

std::uint64_t load(const std::byte* p, std::size_t element) {
    std::uint64_t v = 0;
    std::memcpy(&v, p, element);  // little-endian hosts only (checked in CMake)
    return v;
}

void store_value(std::byte* p, std::uint64_t v, std::size_t element) {
    std::memcpy(p, &v, element);
}

// Wrapping differences of successive unsigned values of `element` bytes.
std::vector<std::byte> delta(std::span<const std::byte> in, std::size_t element) {
    std::vector<std::byte> out(in.size());
    const std::uint64_t mask = element == 8 ? ~0ull : ((1ull << (8 * element)) - 1);
    std::uint64_t previous = 0;
    for (std::size_t i = 0; i < in.size(); i += element) {
        const std::uint64_t v = load(in.data() + i, element);
        store_value(out.data() + i, (v - previous) & mask, element);
        previous = v;
    }
    return out;
}

void undelta(std::span<std::byte> values, std::size_t element) {
    const std::uint64_t mask = element == 8 ? ~0ull : ((1ull << (8 * element)) - 1);
    std::uint64_t previous = 0;
    for (std::size_t i = 0; i < values.size(); i += element) {
        previous = (previous + load(values.data() + i, element)) & mask;
        store_value(values.data() + i, previous, element);
    }
}

bool all_equal(std::span<const std::byte> raw, std::size_t element) {
    for (std::size_t i = element; i < raw.size(); i += element) {
        if (std::memcmp(raw.data() + i, raw.data(), element) != 0) {
            return false;
        }
    }
    return true;
}

std::vector<std::byte> zstd_compress(std::span<const std::byte> in, int level) {
    std::vector<std::byte> out(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), level);
    if (ZSTD_isError(n) != 0) {
        throw ValueError(
            fmt::format("zstd could not compress {} bytes: {}", in.size(), ZSTD_getErrorName(n)));
    }
    out.resize(n);
    return out;
}

void zstd_decompress(std::span<const std::byte> in, std::span<std::byte> out) {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
    if (ZSTD_isError(n) != 0) {
        throw ValueError(fmt::format("the block does not decompress: {}", ZSTD_getErrorName(n)));
    }
    if (n != out.size()) {
        throw ValueError(
            fmt::format("the block decompresses to {} bytes, expected {}", n, out.size()));
    }
}

std::vector<std::byte> lz4_compress(std::span<const std::byte> in) {
    if (in.size() > static_cast<std::size_t>(LZ4_MAX_INPUT_SIZE)) {
        throw ValueError(fmt::format("a block of {} bytes is too large for LZ4", in.size()));
    }
    const int size = static_cast<int>(in.size());
    // Compressed into the thread's scratch, then copied at its size: a zeroed bound-sized
    // array per block cost more than the compression of incompressible floats.
    thread_local std::vector<std::byte> bound;
    bound.resize(std::max(bound.size(), static_cast<std::size_t>(LZ4_compressBound(size))));
    const int n = LZ4_compress_default(reinterpret_cast<const char*>(in.data()),
                                       reinterpret_cast<char*>(bound.data()), size,
                                       static_cast<int>(bound.size()));
    if (n <= 0) {
        throw ValueError(fmt::format("LZ4 could not compress {} bytes", in.size()));
    }
    return {bound.begin(), bound.begin() + n};
}

void lz4_decompress(std::span<const std::byte> in, std::span<std::byte> out) {
    if (in.size() > static_cast<std::size_t>(LZ4_MAX_INPUT_SIZE) ||
        out.size() > static_cast<std::size_t>(LZ4_MAX_INPUT_SIZE) * 255) {
        throw ValueError("the block is too large for LZ4");
    }
    const int n = LZ4_decompress_safe(reinterpret_cast<const char*>(in.data()),
                                      reinterpret_cast<char*>(out.data()),
                                      static_cast<int>(in.size()), static_cast<int>(out.size()));
    if (n < 0 || static_cast<std::size_t>(n) != out.size()) {
        throw ValueError(
            fmt::format("the block does not decompress to the {} bytes expected", out.size()));
    }
}

// The runs of equal `tuple`-byte tuples of `raw`, or nullopt as soon as their encoding
// (4-byte count + tuple each) would exceed `limit` bytes.
std::optional<std::vector<std::byte>> encode_runs(std::span<const std::byte> raw, std::size_t tuple,
                                                  std::size_t limit) {
    std::vector<std::byte> out;
    const std::size_t n = raw.size() / tuple;
    std::size_t i = 0;
    while (i < n) {
        const std::byte* first = raw.data() + i * tuple;
        std::size_t j = i + 1;
        while (j < n && std::memcmp(raw.data() + j * tuple, first, tuple) == 0 &&
               j - i < std::numeric_limits<std::uint32_t>::max()) {
            ++j;
        }
        if (out.size() + 4 + tuple > limit) {
            return std::nullopt;
        }
        const auto count = static_cast<std::uint32_t>(j - i);
        const auto* c = reinterpret_cast<const std::byte*>(&count);
        out.insert(out.end(), c, c + 4);
        out.insert(out.end(), first, first + tuple);
        i = j;
    }
    return out;
}

// Fills `count` tuples of T (a tuple as one word) or of `tuple` bytes.
template <typename T>
std::byte* fill_words(std::byte* at, const std::byte* value, std::size_t count) {
    T v;
    std::memcpy(&v, value, sizeof(T));
    auto* words = reinterpret_cast<T*>(at);
    std::fill(words, words + count, v);
    return at + count * sizeof(T);
}

template <std::size_t Tuple>
std::byte* fill_tuples(std::byte* at, const std::byte* value, std::size_t count) {
    for (std::size_t k = 0; k < count; ++k, at += Tuple) {
        std::memcpy(at, value, Tuple);
    }
    return at;
}

// Decodes the runs of a block of `total` tuples into `out`, which may hold only its first
// tuples: filling stops there.
void decode_runs(std::span<const std::byte> stored, std::span<std::byte> out, std::size_t tuple,
                 std::size_t total) {
    const std::size_t record = 4 + tuple;
    if (stored.size() % record != 0) {
        throw ValueError(fmt::format("a runs block of {} bytes is not made of {}-byte runs",
                                     stored.size(), record));
    }
    std::byte* at = out.data();
    std::size_t left = total;
    std::size_t room = out.size() / tuple;
    for (std::size_t r = 0; r < stored.size() && room > 0; r += record) {
        std::uint32_t stored_count = 0;
        std::memcpy(&stored_count, stored.data() + r, 4);
        if (stored_count == 0 || stored_count > left) {
            throw ValueError(fmt::format("a run of {} tuples where {} remain", stored_count, left));
        }
        left -= stored_count;
        const std::size_t count = std::min<std::size_t>(stored_count, room);
        room -= count;
        const std::byte* value = stored.data() + r + 4;
        switch (tuple) {
            case 4:
                at = fill_words<std::uint32_t>(at, value, count);
                break;
            case 8:
                at = fill_words<std::uint64_t>(at, value, count);
                break;
            case 12:
                at = fill_tuples<12>(at, value, count);
                break;
            default:
                for (std::size_t k = 0; k < count; ++k, at += tuple) {
                    std::memcpy(at, value, tuple);
                }
        }
    }
    if (room != 0 || (out.size() / tuple == total && left != 0)) {
        throw ValueError(fmt::format("the runs stop {} tuples short", room + left));
    }
}

[[noreturn]] void throw_undecodable(Codec codec) {
    if (is_predicted(codec)) {
        throw ValueError(
            fmt::format("a '{}' block decodes only with the step before it", codec_name(codec)));
    }
    throw ValueError(fmt::format("unknown codec {}", static_cast<int>(codec)));
}

void check_element(std::size_t size, std::size_t element) {
    if (element < 1 || element > 8 || size % element != 0) {
        throw ValueError(
            fmt::format("a block of {} bytes is not made of {}-byte values", size, element));
    }
}

}  // namespace

std::size_t value_size(ValueType type) {
    switch (type) {
        case ValueType::float32:
        case ValueType::int32:
        case ValueType::uint32:
            return 4;
        case ValueType::float64:
        case ValueType::int64:
        case ValueType::uint64:
            return 8;
        case ValueType::uint8:
            return 1;
    }
    return 0;
}

std::string_view value_type_name(ValueType type) {
    return kTypeNames.at(static_cast<std::size_t>(type));
}

std::optional<ValueType> value_type_from_name(std::string_view name) {
    for (std::size_t i = 0; i < kTypeNames.size(); ++i) {
        if (kTypeNames[i] == name) {
            return static_cast<ValueType>(i);
        }
    }
    return std::nullopt;
}

std::string_view codec_name(Codec codec) {
    return kCodecNames.at(static_cast<std::size_t>(codec));
}

std::optional<Codec> codec_from_name(std::string_view name) {
    for (std::size_t i = 0; i < kCodecNames.size(); ++i) {
        if (kCodecNames[i] == name) {
            return static_cast<Codec>(i);
        }
    }
    return std::nullopt;
}

EncodedBlock encode_block(std::span<const std::byte> raw, std::size_t element_size, Codec preferred,
                          int level, std::size_t components) {
    check_element(raw.size(), element_size);
    EncodedBlock b;
    if (!raw.empty() && raw.size() > element_size && all_equal(raw, element_size)) {
        b.codec = Codec::constant;
        b.bytes.assign(raw.begin(), raw.begin() + static_cast<std::ptrdiff_t>(element_size));
        return b;
    }
    const std::size_t tuple = element_size * std::max<std::size_t>(components, 1);
    if (preferred == Codec::lz4 && raw.size() % tuple == 0) {
        if (auto runs = encode_runs(raw, tuple, raw.size() / 8)) {
            b.codec = Codec::runs;
            b.bytes = std::move(*runs);
            return b;
        }
    }
    if (preferred == Codec::shuffle_zstd || preferred == Codec::delta_shuffle_zstd ||
        preferred == Codec::lz4) {
        std::vector<std::byte> packed;
        if (preferred == Codec::lz4) {
            packed = lz4_compress(raw);
        } else if (preferred == Codec::delta_shuffle_zstd) {
            packed = shuffle_zstd_bytes(delta(raw, element_size), element_size, level);
        } else {
            packed = shuffle_zstd_bytes(raw, element_size, level);
        }
        // zstd is kept when it saves 10 %; LZ4, chosen for load speed, only when it saves a
        // quarter: below that a raw block loads faster (a plain read into the output).
        const std::size_t keep_percent = preferred == Codec::lz4 ? 75 : 90;
        if (packed.size() * 100 <= raw.size() * keep_percent) {
            b.codec = preferred;
            b.bytes = std::move(packed);
            return b;
        }
    }
    b.codec = Codec::raw;
    b.borrowed = raw;
    return b;
}

std::vector<std::byte> shuffle_zstd_bytes(std::span<const std::byte> raw, std::size_t element_size,
                                          int level) {
    std::vector<std::byte> shuffled(raw.size());
    byte_shuffle(raw, shuffled, element_size);
    return zstd_compress(shuffled, level);
}

void unshuffle_zstd_bytes(std::span<const std::byte> stored, std::span<std::byte> out,
                          std::size_t element_size) {
    std::vector<std::byte> shuffled(out.size());
    zstd_decompress(stored, shuffled);
    byte_unshuffle(shuffled, out, element_size);
}

void decode_block(Codec codec, std::span<const std::byte> stored, std::span<std::byte> out,
                  std::size_t element_size, std::size_t components) {
    check_element(out.size(), element_size);
    switch (codec) {
        case Codec::raw:
            if (stored.size() != out.size()) {
                throw ValueError(
                    fmt::format("a raw block of {} bytes, expected {}", stored.size(), out.size()));
            }
            std::memcpy(out.data(), stored.data(), out.size());
            return;
        case Codec::constant:
            if (stored.size() != element_size) {
                throw ValueError(fmt::format("a constant block of {} bytes, expected {}",
                                             stored.size(), element_size));
            }
            if (element_size == 4) {  // radius, material: a fill the compiler vectorises
                std::uint32_t v = 0;
                std::memcpy(&v, stored.data(), 4);
                auto* words = reinterpret_cast<std::uint32_t*>(out.data());
                std::fill(words, words + out.size() / 4, v);
                return;
            }
            for (std::size_t i = 0; i < out.size(); i += element_size) {
                std::memcpy(out.data() + i, stored.data(), element_size);
            }
            return;
        case Codec::lz4:
            lz4_decompress(stored, out);
            return;
        case Codec::runs: {
            const std::size_t tuple = element_size * std::max<std::size_t>(components, 1);
            if (out.size() % tuple != 0) {
                throw ValueError(
                    fmt::format("a runs block of {} bytes is not made of {}-byte "
                                "tuples",
                                out.size(), tuple));
            }
            decode_runs(stored, out, tuple, out.size() / tuple);
            return;
        }
        case Codec::shuffle_zstd:
        case Codec::delta_shuffle_zstd:
            unshuffle_zstd_bytes(stored, out, element_size);
            if (codec == Codec::delta_shuffle_zstd) {
                undelta(out, element_size);
            }
            return;
        case Codec::predicted_pack:
        case Codec::predicted_zstd:
        case Codec::quantized:
            break;
    }
    throw_undecodable(codec);
}

void decode_block_prefix(Codec codec, std::span<const std::byte> stored, std::span<std::byte> out,
                         std::size_t raw_size, std::size_t element_size, std::size_t components) {
    const std::size_t tuple = element_size * std::max<std::size_t>(components, 1);
    if (out.size() > raw_size || out.size() % tuple != 0 || raw_size % tuple != 0) {
        throw ValueError(fmt::format("{} bytes asked of a block of {} bytes of {}-byte tuples",
                                     out.size(), raw_size, tuple));
    }
    if (out.size() == raw_size) {
        decode_block(codec, stored, out, element_size, components);
        return;
    }
    switch (codec) {
        case Codec::raw:
            if (stored.size() != raw_size) {
                throw ValueError(
                    fmt::format("a raw block of {} bytes, expected {}", stored.size(), raw_size));
            }
            std::memcpy(out.data(), stored.data(), out.size());
            return;
        case Codec::runs:
            decode_runs(stored, out, tuple, raw_size / tuple);
            return;
        case Codec::lz4: {
            if (stored.size() > static_cast<std::size_t>(LZ4_MAX_INPUT_SIZE) ||
                raw_size > static_cast<std::size_t>(LZ4_MAX_INPUT_SIZE)) {
                throw ValueError("the block is too large for LZ4");
            }
            const int want = static_cast<int>(out.size());
            const int n = LZ4_decompress_safe_partial(reinterpret_cast<const char*>(stored.data()),
                                                      reinterpret_cast<char*>(out.data()),
                                                      static_cast<int>(stored.size()), want, want);
            if (n != want) {
                throw ValueError(
                    fmt::format("the block does not decompress to the {} bytes "
                                "asked of it",
                                out.size()));
            }
            return;
        }
        case Codec::constant:
            decode_block(codec, stored, out, element_size, components);  // a fill of `out`
            return;
        case Codec::shuffle_zstd:
        case Codec::delta_shuffle_zstd: {
            std::vector<std::byte> whole(raw_size);
            decode_block(codec, stored, whole, element_size, components);
            std::memcpy(out.data(), whole.data(), out.size());
            return;
        }
        case Codec::predicted_pack:
        case Codec::predicted_zstd:
        case Codec::quantized:
            break;
    }
    throw_undecodable(codec);
}

void decode_block_rows(Codec codec, std::span<const std::byte> stored, std::span<std::byte> out,
                       std::size_t raw_size, std::size_t element_size, std::size_t components,
                       std::span<const std::uint32_t> rows) {
    if (rows.empty()) {
        return;
    }
    const std::size_t tuple = element_size * std::max<std::size_t>(components, 1);
    const std::size_t end = (std::size_t{rows.back()} + 1) * tuple;
    if (end > raw_size || end > out.size() || raw_size % tuple != 0) {
        throw ValueError(fmt::format("row {} asked of a block of {} bytes of {}-byte tuples",
                                     rows.back(), raw_size, tuple));
    }
    switch (codec) {
        case Codec::raw:
            if (stored.size() != raw_size) {
                throw ValueError(
                    fmt::format("a raw block of {} bytes, expected {}", stored.size(), raw_size));
            }
            for (const auto r : rows) {
                std::memcpy(out.data() + r * tuple, stored.data() + r * tuple, tuple);
            }
            return;
        case Codec::constant:
            if (stored.size() != element_size) {
                throw ValueError(fmt::format("a constant block of {} bytes, expected {}",
                                             stored.size(), element_size));
            }
            for (const auto r : rows) {
                for (std::size_t k = 0; k < tuple; k += element_size) {
                    std::memcpy(out.data() + r * tuple + k, stored.data(), element_size);
                }
            }
            return;
        case Codec::runs: {
            // Walk the runs beside the ascending rows; the counts are checked as decode does.
            const std::size_t record = 4 + tuple;
            if (stored.size() % record != 0) {
                throw ValueError(
                    fmt::format("a runs block of {} bytes is not made of {}-byte "
                                "runs",
                                stored.size(), record));
            }
            std::size_t run_end = 0;  // tuples covered by the runs so far
            std::size_t k = 0;
            for (std::size_t at = 0; at < stored.size() && k < rows.size(); at += record) {
                std::uint32_t count = 0;
                std::memcpy(&count, stored.data() + at, 4);
                if (count == 0 || count > raw_size / tuple - run_end) {
                    throw ValueError(fmt::format("a run of {} tuples where {} remain", count,
                                                 raw_size / tuple - run_end));
                }
                run_end += count;
                for (; k < rows.size() && rows[k] < run_end; ++k) {
                    std::memcpy(out.data() + std::size_t{rows[k]} * tuple, stored.data() + at + 4,
                                tuple);
                }
            }
            if (k < rows.size()) {
                throw ValueError(fmt::format("the runs stop before row {}", rows[k]));
            }
            return;
        }
        case Codec::lz4:
        case Codec::shuffle_zstd:
        case Codec::delta_shuffle_zstd:
            decode_block_prefix(codec, stored, out.first(end), raw_size, element_size, components);
            return;
        case Codec::predicted_pack:
        case Codec::predicted_zstd:
        case Codec::quantized:
            break;
    }
    throw_undecodable(codec);
}

std::uint64_t checksum(std::span<const std::byte> bytes) {
#if defined(__x86_64__)
    // The same hash through libxxhash's run-time choice of AVX2/AVX-512 code: 2-3x the speed of
    // the SSE2 baseline, and every block a read touches is hashed.
    return XXH3_64bits_dispatch(bytes.data(), bytes.size());
#else
    return XXH3_64bits(bytes.data(), bytes.size());
#endif
}

StreamingChecksum::StreamingChecksum() : state_(XXH3_createState()) {
    if (state_ == nullptr) {
        throw std::bad_alloc();
    }
    XXH3_64bits_reset(static_cast<XXH3_state_t*>(state_));
}

StreamingChecksum::~StreamingChecksum() {
    XXH3_freeState(static_cast<XXH3_state_t*>(state_));
}

void StreamingChecksum::update(std::span<const std::byte> bytes) {
#if defined(__x86_64__)
    XXH3_64bits_update_dispatch(static_cast<XXH3_state_t*>(state_), bytes.data(), bytes.size());
#else
    XXH3_64bits_update(static_cast<XXH3_state_t*>(state_), bytes.data(), bytes.size());
#endif
}

std::uint64_t StreamingChecksum::digest() const {
    return XXH3_64bits_digest(static_cast<const XXH3_state_t*>(state_));
}

}  // namespace granary::store
