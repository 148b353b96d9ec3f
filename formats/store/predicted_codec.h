#pragma once
// The codecs of float32 column blocks at later steps of a chunk: each value is predicted from the
// same row at the step before (a position from its previous position and the velocity at both
// steps, anything else by its previous value), and only the residual is stored: the difference
// of the two floats' bit patterns in float order, zigzagged so that small misses either way
// are small numbers, then bit-packed (fast) or byte-shuffled and zstd-compressed (compact).
// Lossless for every bit pattern, NaN included (docs/store-format.md §Predicted blocks).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "formats/store/block_codec.h"

namespace granary::store {

/// How a block's values are predicted (stored in the block's header).
enum class Predictor : std::uint8_t {
    /// The same row's value at the step before.
    previous = 0,
    /// Positions: x_prev + h · (v_prev + v), h = Δt / 2 (the trapezoid rule, as the tracker
    /// predicts), with v the velocity attribute the header names.
    trapezoid = 1,
    /// Zero: a quantized block at a chunk's first step, which has no step before it.
    none = 2,
};

/// What a predicted block is predicted from: spans of the same rows as the block.
struct Prediction {
    Predictor predictor = Predictor::previous;
    std::span<const float> previous;  ///< the block's column at the step before
    /// trapezoid: the velocity column at the step before and at this step, and h.
    std::span<const float> velocity_before;
    std::span<const float> velocity_now;
    std::uint16_t velocity_attribute = 0;  ///< its index among the manifest's attributes
    float half_dt = 0.0f;
};

/// The header of a predicted block, enough for a reader to know what to decode first.
struct PredictedHeader {
    Predictor predictor = Predictor::previous;
    std::uint16_t velocity_attribute = 0;
    float half_dt = 0.0f;
    double quantum = 0.0;  ///< quantized blocks: the spacing values are multiples of
};
inline constexpr std::size_t kPredictedHeaderSize = 8;
/// A quantized block's header: the predicted header, then the quantum (float64).
inline constexpr std::size_t kQuantizedHeaderSize = 16;

/// The quantum that keeps every value of `values` within `precision` of itself once rounded
/// to a multiple of it and stored as float32: 2·precision less two float steps at the largest
/// |value|. Throws ValueError when float32 cannot resolve `precision` there, or a value is not
/// finite.
[[nodiscard]] double quantum_for(std::span<const float> values, double precision);
/// Rounds `values` in place to float32 multiples of `quantum` (as the quantized codec stores
/// them).
void quantize(std::span<float> values, double quantum);
/// Encodes values already quantized to `quantum` as their multiples' differences from the
/// prediction's (Predictor::none at a chunk's first step), bit-packed; nothing when a
/// difference does not fit in 32 bits or the prediction is not finite.
[[nodiscard]] std::optional<EncodedBlock> encode_quantized(std::span<const float> values,
                                                           std::size_t components,
                                                           const Prediction& prediction,
                                                           double quantum);

/// Encodes `values` (tuples of `components`) against `prediction` with `codec`
/// (Codec::predicted_pack or Codec::predicted_zstd), or nothing when that would not save
/// `keep_percent` of the raw size.
[[nodiscard]] std::optional<EncodedBlock> encode_predicted(std::span<const float> values,
                                                           std::size_t components,
                                                           const Prediction& prediction,
                                                           Codec codec, int level,
                                                           std::size_t keep_percent = 90);

/// Parses and checks a predicted block's header (ValueError when malformed).
[[nodiscard]] PredictedHeader predicted_header(std::span<const std::byte> stored);

/// Decodes a predicted or quantized block into `out` (the block's raw size in floats). `prediction`
/// must be what the header names (the spans as long as `out`). Throws ValueError when the bytes do
/// not decode to exactly that size.
void decode_predicted(Codec codec, std::span<const std::byte> stored, std::size_t components,
                      const Prediction& prediction, std::span<float> out);

/// The predicted values themselves (for tests and for the encoder).
void predict(const Prediction& prediction, std::span<float> out);

}  // namespace granary::store
