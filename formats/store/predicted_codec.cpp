// Compiled with -ffp-contract=off (formats/store/CMakeLists.txt): the prediction must round the
// same on every machine that reads the store, so h · (v0 + v1) + x0 is never fused into an FMA.
#include "formats/store/predicted_codec.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <utility>

#include "core/error.h"

namespace granary::store {
namespace {

constexpr std::size_t kGroup = 32;  // values per bit-packed group: 32 × w bits = w words

// Float bit patterns in the order of the floats they hold (-0 just below +0), so that the
// difference of two keys counts the representable floats between them.
std::uint32_t order_key(std::uint32_t bits) {
    return (bits & 0x80000000u) != 0 ? ~bits : bits | 0x80000000u;
}

std::uint32_t from_order_key(std::uint32_t key) {
    return (key & 0x80000000u) != 0 ? key & 0x7fffffffu : ~key;
}

std::uint32_t zigzag(std::uint32_t difference) {
    const auto signed_difference = static_cast<std::int32_t>(difference);
    return (difference << 1) ^ static_cast<std::uint32_t>(signed_difference >> 31);
}

std::uint32_t unzigzag(std::uint32_t z) {
    return (z >> 1) ^ (0u - (z & 1u));
}

// Scratch arrays of the calling thread, reused: encoding and decoding run per block, millions
// of times, and value-initialising fresh arrays each time showed up as a tenth of a conversion.
// `Slot` tells apart the arrays one call needs at once.
template <typename T, int Slot>
std::span<T> scratch(std::size_t n) {
    thread_local std::vector<T> buffer;
    if (buffer.size() < n) {
        buffer.resize(n);
    }
    return std::span<T>(buffer.data(), n);
}

void residuals(std::span<const float> values, std::span<const float> guess,
               std::span<std::uint32_t> z) {
    for (std::size_t i = 0; i < values.size(); ++i) {
        const auto x = std::bit_cast<std::uint32_t>(values[i]);
        const auto p = std::bit_cast<std::uint32_t>(guess[i]);
        z[i] = zigzag(order_key(x) - order_key(p));
    }
}

void restore(std::span<const std::uint32_t> z, std::span<const float> guess, std::span<float> out) {
    for (std::size_t i = 0; i < out.size(); ++i) {
        const auto p = std::bit_cast<std::uint32_t>(guess[i]);
        out[i] = std::bit_cast<float>(from_order_key(order_key(p) + unzigzag(z[i])));
    }
}

unsigned width_of(const std::uint32_t* group) {
    std::uint32_t any = 0;
    for (std::size_t j = 0; j < kGroup; ++j) {
        any |= group[j];
    }
    return static_cast<unsigned>(std::bit_width(any));
}

// Group g of component plane k: the values (g·32 + j)·components + k, zero past the end.
void gather_group(std::span<const std::uint32_t> z, std::size_t components, std::size_t k,
                  std::size_t g, std::uint32_t* group) {
    for (std::size_t j = 0; j < kGroup; ++j) {
        const std::size_t i = (g * kGroup + j) * components + k;
        group[j] = i < z.size() ? z[i] : 0;
    }
}

void pack_group(const std::uint32_t* group, unsigned w, std::uint32_t* words) {
    std::uint64_t bits = 0;
    unsigned held = 0;
    for (std::size_t j = 0; j < kGroup; ++j) {
        bits |= static_cast<std::uint64_t>(group[j]) << held;
        held += w;
        if (held >= 32) {
            *words++ = static_cast<std::uint32_t>(bits);
            bits >>= 32;
            held -= 32;
        }
    }
}

// One group of 32 values `W` bits wide; with the width a constant the loop unrolls into fixed
// shifts (three to four times the speed of a loop over a run-time width, and every step load
// decodes every value).
template <unsigned W>
void unpack_fixed(const std::uint32_t* words, std::uint32_t* group) {
    if constexpr (W == 0) {
        std::fill_n(group, kGroup, 0u);
    } else {
        constexpr std::uint32_t mask = W == 32 ? ~0u : (1u << W) - 1u;
        for (unsigned j = 0; j < kGroup; ++j) {
            const unsigned bit = j * W;
            const unsigned word = bit / 32;
            const unsigned shift = bit % 32;
            std::uint64_t v = words[word];
            if (shift + W > 32) {
                v |= static_cast<std::uint64_t>(words[word + 1]) << 32;
            }
            group[j] = static_cast<std::uint32_t>(v >> shift) & mask;
        }
    }
}

using Unpacker = void (*)(const std::uint32_t*, std::uint32_t*);

template <unsigned... W>
constexpr std::array<Unpacker, sizeof...(W)> unpackers(std::integer_sequence<unsigned, W...>) {
    return {&unpack_fixed<W>...};
}

void unpack_group(const std::uint32_t* words, unsigned w, std::uint32_t* group) {
    static constexpr auto table = unpackers(std::make_integer_sequence<unsigned, 33>{});
    table[w](words, group);
}

std::size_t groups_of(std::size_t values, std::size_t components) {
    return (values / components + kGroup - 1) / kGroup;
}

// Layout after the header: a width byte per group (plane by plane), then each group's words.
// The widths come first and give the size, so a block that would not be worth it (velocities
// that change as much as they are large) is not packed at all.
std::optional<std::vector<std::byte>> pack(std::span<const std::uint32_t> z, std::size_t components,
                                           std::size_t header_bytes, std::size_t limit) {
    const std::size_t groups = groups_of(z.size(), components);
    std::vector<std::uint8_t> widths(groups * components);
    std::size_t words = 0;
    std::uint32_t group[kGroup];
    for (std::size_t k = 0; k < components; ++k) {
        for (std::size_t g = 0; g < groups; ++g) {
            gather_group(z, components, k, g, group);
            widths[k * groups + g] = static_cast<std::uint8_t>(width_of(group));
            words += widths[k * groups + g];
        }
    }
    const std::size_t size = header_bytes + widths.size() + 4 * words;
    if (size > limit) {
        return std::nullopt;
    }
    std::vector<std::byte> out;
    out.reserve(size);
    out.resize(header_bytes);
    const auto* w = reinterpret_cast<const std::byte*>(widths.data());
    out.insert(out.end(), w, w + widths.size());
    std::uint32_t packed[kGroup];
    for (std::size_t k = 0; k < components; ++k) {
        for (std::size_t g = 0; g < groups; ++g) {
            const unsigned width = widths[k * groups + g];
            gather_group(z, components, k, g, group);
            pack_group(group, width, packed);
            const auto* bytes = reinterpret_cast<const std::byte*>(packed);
            out.insert(out.end(), bytes, bytes + 4 * width);
        }
    }
    return out;
}

void unpack(std::span<const std::byte> body, std::size_t components, std::span<std::uint32_t> z) {
    const std::size_t groups = groups_of(z.size(), components);
    if (body.size() < groups * components) {
        throw ValueError(fmt::format("a predicted block of {} bytes cannot hold its {} widths",
                                     body.size(), groups * components));
    }
    const auto* widths = reinterpret_cast<const std::uint8_t*>(body.data());
    std::size_t words = 0;
    for (std::size_t i = 0; i < groups * components; ++i) {
        if (widths[i] > 32) {
            throw ValueError(fmt::format("a predicted block's group {} is {} bits wide", i,
                                         static_cast<int>(widths[i])));
        }
        words += widths[i];
    }
    if (body.size() != groups * components + 4 * words) {
        throw ValueError(fmt::format("a predicted block of {} bytes, its widths say {}",
                                     body.size(), groups * components + 4 * words));
    }
    const auto packed = scratch<std::uint32_t, 2>(words + 1);  // the stored words are unaligned
    std::memcpy(packed.data(), body.data() + groups * components, 4 * words);
    const std::uint32_t* at = packed.data();
    std::uint32_t group[kGroup];
    for (std::size_t k = 0; k < components; ++k) {
        for (std::size_t g = 0; g < groups; ++g) {
            const unsigned w = widths[k * groups + g];
            unpack_group(at, w, group);
            at += w;
            for (std::size_t j = 0; j < kGroup; ++j) {
                const std::size_t i = (g * kGroup + j) * components + k;
                if (i < z.size()) {
                    z[i] = group[j];
                }
            }
        }
    }
}

void put_header(const Prediction& p, std::vector<std::byte>& out) {
    const bool trapezoid = p.predictor == Predictor::trapezoid;
    const std::uint16_t velocity = trapezoid ? p.velocity_attribute : 0;
    const float half_dt = trapezoid ? p.half_dt : 0.0f;
    out[0] = static_cast<std::byte>(p.predictor);
    out[1] = std::byte{0};
    std::memcpy(out.data() + 2, &velocity, 2);
    std::memcpy(out.data() + 4, &half_dt, 4);
}

void check_prediction(const Prediction& p, std::size_t values) {
    if (p.predictor == Predictor::none) {
        return;
    }
    const bool sized = p.previous.size() == values &&
                       (p.predictor == Predictor::previous ||
                        (p.velocity_before.size() == values && p.velocity_now.size() == values));
    if (!sized) {
        throw ValueError(
            fmt::format("a prediction for {} values is given {}", values, p.previous.size()));
    }
}

}  // namespace

void predict(const Prediction& p, std::span<float> out) {
    check_prediction(p, out.size());
    if (p.predictor == Predictor::none) {
        std::fill(out.begin(), out.end(), 0.0f);
        return;
    }
    if (p.predictor == Predictor::previous) {
        std::copy(p.previous.begin(), p.previous.end(), out.begin());
        return;
    }
    const float h = p.half_dt;
    for (std::size_t i = 0; i < out.size(); ++i) {
        const float sum = p.velocity_before[i] + p.velocity_now[i];
        const float step = h * sum;
        out[i] = p.previous[i] + step;
    }
}

namespace {

// The prediction of `n` values: the previous values themselves (no copy) or computed into the
// thread's scratch.
std::span<const float> predicted(const Prediction& p, std::size_t n) {
    if (p.predictor == Predictor::previous) {
        check_prediction(p, n);
        return p.previous;
    }
    const auto guess = scratch<float, 0>(n);
    predict(p, guess);
    return guess;
}

}  // namespace

std::optional<EncodedBlock> encode_predicted(std::span<const float> values, std::size_t components,
                                             const Prediction& prediction, Codec codec, int level,
                                             std::size_t keep_percent) {
    if (components == 0 || values.size() % components != 0) {
        throw ValueError(fmt::format("{} values are not tuples of {}", values.size(), components));
    }
    const auto guess = predicted(prediction, values.size());
    const auto z = scratch<std::uint32_t, 1>(values.size());
    residuals(values, guess, z);
    EncodedBlock b;
    b.codec = codec;
    const std::size_t limit = values.size() * 4 * keep_percent / 100;
    if (codec == Codec::predicted_pack) {
        auto packed = pack(z, components, kPredictedHeaderSize, limit);
        if (!packed) {
            return std::nullopt;
        }
        b.bytes = std::move(*packed);
    } else if (codec == Codec::predicted_zstd) {
        const auto packed = shuffle_zstd_bytes(std::as_bytes(z), 4, level);
        b.bytes.resize(kPredictedHeaderSize + packed.size());
        std::memcpy(b.bytes.data() + kPredictedHeaderSize, packed.data(), packed.size());
    } else {
        throw ValueError(fmt::format("codec '{}' does not predict", codec_name(codec)));
    }
    if (b.bytes.size() > limit) {
        return std::nullopt;
    }
    put_header(prediction, b.bytes);
    return b;
}

PredictedHeader predicted_header(std::span<const std::byte> stored) {
    if (stored.size() < kPredictedHeaderSize) {
        throw ValueError(fmt::format("a predicted block of {} bytes has no {}-byte header",
                                     stored.size(), kPredictedHeaderSize));
    }
    const auto predictor = static_cast<std::uint8_t>(stored[0]);
    if (predictor > 2 || stored[1] != std::byte{0}) {
        throw ValueError(fmt::format("a predicted block names predictor {}", predictor));
    }
    PredictedHeader h;
    h.predictor = static_cast<Predictor>(predictor);
    std::memcpy(&h.velocity_attribute, stored.data() + 2, 2);
    std::memcpy(&h.half_dt, stored.data() + 4, 4);
    return h;
}

double quantum_for(std::span<const float> values, double precision) {
    float largest = 0.0f;
    for (const float v : values) {
        if (!std::isfinite(v)) {
            throw ValueError(
                fmt::format("a position is {}: --position-precision needs finite "
                            "positions",
                            v));
        }
        largest = std::max(largest, std::abs(v));
    }
    const double ulp = std::nextafter(largest, std::numeric_limits<float>::infinity()) - largest;
    const double quantum = 2.0 * precision - 2.0 * ulp;
    // The multiples must also be told apart once stored as floats: two float steps at least.
    if (quantum < 2.0 * ulp) {
        throw ValueError(
            fmt::format("--position-precision {} is finer than float32 holds at "
                        "|x| = {} (one float step there is {})",
                        precision, largest, ulp));
    }
    return quantum;
}

void quantize(std::span<float> values, double quantum) {
    for (auto& v : values) {
        // Through the integer multiple, exactly as the decoder rebuilds it (so -0 becomes 0).
        const auto m = static_cast<std::int64_t>(std::nearbyint(static_cast<double>(v) / quantum));
        v = static_cast<float>(static_cast<double>(m) * quantum);
    }
}

namespace {

// The multiple of `quantum` nearest v (v finite, the quotient within 2^62).
std::optional<std::int64_t> multiple(float v, double quantum) {
    const double m = std::nearbyint(static_cast<double>(v) / quantum);
    if (!std::isfinite(m) || std::abs(m) > 4.0e18) {
        return std::nullopt;
    }
    return static_cast<std::int64_t>(m);
}

void decode_quantized(std::span<const std::byte> stored, std::size_t components,
                      const Prediction& prediction, std::span<float> out) {
    double quantum = 0.0;
    if (stored.size() < kQuantizedHeaderSize) {
        throw ValueError(fmt::format("a quantized block of {} bytes has no {}-byte header",
                                     stored.size(), kQuantizedHeaderSize));
    }
    std::memcpy(&quantum, stored.data() + kPredictedHeaderSize, 8);
    if (!(quantum > 0.0) || !std::isfinite(quantum)) {
        throw ValueError(fmt::format("a quantized block's quantum is {}", quantum));
    }
    const auto z = scratch<std::uint32_t, 1>(out.size());
    unpack(stored.subspan(kQuantizedHeaderSize), components, z);
    const auto guess = predicted(prediction, out.size());
    for (std::size_t i = 0; i < out.size(); ++i) {
        const auto p = multiple(guess[i], quantum);
        if (!p) {
            throw ValueError("a quantized block's prediction is not finite");
        }
        const auto r = static_cast<std::int32_t>(unzigzag(z[i]));
        out[i] = static_cast<float>(static_cast<double>(*p + r) * quantum);
    }
}

}  // namespace

std::optional<EncodedBlock> encode_quantized(std::span<const float> values, std::size_t components,
                                             const Prediction& prediction, double quantum) {
    if (components == 0 || values.size() % components != 0 || !(quantum > 0.0)) {
        throw ValueError(fmt::format("{} values are not tuples of {} with a positive quantum",
                                     values.size(), components));
    }
    const auto guess = predicted(prediction, values.size());
    const auto z = scratch<std::uint32_t, 1>(values.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
        const auto q = multiple(values[i], quantum);
        const auto p = multiple(guess[i], quantum);
        if (!q || !p || *q - *p > INT32_MAX || *q - *p < INT32_MIN) {
            return std::nullopt;
        }
        z[i] = zigzag(static_cast<std::uint32_t>(static_cast<std::int32_t>(*q - *p)));
    }
    auto packed = pack(z, components, kQuantizedHeaderSize, values.size() * 4);
    if (!packed) {
        return std::nullopt;
    }
    put_header(prediction, *packed);
    std::memcpy(packed->data() + kPredictedHeaderSize, &quantum, 8);
    return EncodedBlock{Codec::quantized, std::move(*packed), {}};
}

void decode_predicted(Codec codec, std::span<const std::byte> stored, std::size_t components,
                      const Prediction& prediction, std::span<float> out) {
    if (components == 0 || out.size() % components != 0) {
        throw ValueError(fmt::format("{} values are not tuples of {}", out.size(), components));
    }
    const auto header = predicted_header(stored);
    if (header.predictor != prediction.predictor) {
        throw ValueError("a predicted block decoded with another predictor than its own");
    }
    Prediction p = prediction;
    p.half_dt = header.half_dt;
    if (codec == Codec::quantized) {
        decode_quantized(stored, components, p, out);
        return;
    }
    const auto body = stored.subspan(kPredictedHeaderSize);
    const auto z = scratch<std::uint32_t, 1>(out.size());
    if (codec == Codec::predicted_pack) {
        unpack(body, components, z);
    } else if (codec == Codec::predicted_zstd) {
        unshuffle_zstd_bytes(body, std::as_writable_bytes(z), 4);
    } else {
        throw ValueError(fmt::format("codec '{}' does not predict", codec_name(codec)));
    }
    const auto guess = predicted(p, out.size());
    restore(z, guess, out);
}

}  // namespace granary::store
