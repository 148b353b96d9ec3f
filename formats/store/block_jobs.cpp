#include "formats/store/block_jobs.h"

#include <tbb/parallel_pipeline.h>

namespace granary::store {
namespace {

std::span<const float> floats_of(const BlockJob& j) {
    return {reinterpret_cast<const float*>(j.raw.data()), j.raw.size() / sizeof(float)};
}

// Compact stores take whichever is smallest of the residuals bit-packed, the residuals
// through zstd, and the values themselves through zstd: positions pack best, velocities that
// change as much as they are large are smallest as themselves (zstd still squeezes their
// sign and exponent bytes), constant-per-particle columns vanish either way.
EncodedBlock smallest_predicted(const BlockJob& j, int level) {
    EncodedBlock best;
    best.borrowed = j.raw;  // raw, unless something is smaller
    auto consider = [&](std::optional<EncodedBlock> b) {
        if (b && b->stored().size() < best.stored().size()) {
            best = std::move(*b);
        }
    };
    consider(encode_predicted(floats_of(j), j.components, *j.prediction, Codec::predicted_pack,
                              level, 100));
    consider(encode_predicted(floats_of(j), j.components, *j.prediction, Codec::predicted_zstd,
                              level, 100));
    consider(EncodedBlock{Codec::shuffle_zstd, shuffle_zstd_bytes(j.raw, 4, level), {}});
    return best;
}

EncodedBlock encode_job(const BlockJob& j, int level) {
    if (j.quantum > 0.0) {
        if (auto b = encode_block(j.raw, 4, Codec::raw, level); b.codec == Codec::constant) {
            return b;
        }
        Prediction p;
        p.predictor = Predictor::none;  // a chunk's first step
        if (j.prediction) {
            p = *j.prediction;
        }
        if (auto b = encode_quantized(floats_of(j), j.components, p, j.quantum)) {
            return std::move(*b);
        }
        // Else the rounded values, stored exactly as below.
    }
    if (!j.prediction) {
        auto b = encode_block(j.raw, value_size(j.type), j.codec, level, j.components);
        // A compact store's first step of a chunk keeps any saving zstd makes.
        if (b.codec == Codec::raw && j.predicted_codec == Codec::predicted_zstd) {
            auto z = shuffle_zstd_bytes(j.raw, value_size(j.type), level);
            if (z.size() < j.raw.size()) {
                return {Codec::shuffle_zstd, std::move(z), {}};
            }
        }
        return b;
    }
    // A block whose every value is the same is smaller and faster stored once.
    if (auto b = encode_block(j.raw, 4, Codec::raw, level); b.codec == Codec::constant) {
        return b;
    }
    if (j.predicted_codec == Codec::predicted_zstd) {
        return smallest_predicted(j, level);
    }
    if (auto b =
            encode_predicted(floats_of(j), j.components, *j.prediction, j.predicted_codec, level)) {
        return std::move(*b);
    }
    // Values the step before does not predict (velocities in collisional flow) have no runs or
    // repeats for LZ4 either: stored raw without trying.
    const Codec fallback = j.codec == Codec::lz4 ? Codec::raw : j.codec;
    return encode_block(j.raw, value_size(j.type), fallback, level, j.components);
}

}  // namespace

void encode_and_write(std::vector<BlockJob>& jobs, ChunkWriter& writer, int zstd_level) {
    // Blocks are appended (written and hashed) in order while later ones are still being
    // encoded: the writes overlap the encoding instead of following it.
    constexpr std::size_t kInFlight = 32;
    std::size_t next = 0;
    tbb::parallel_pipeline(
        kInFlight,
        tbb::make_filter<void, BlockJob*>(tbb::filter_mode::serial_in_order,
                                          [&](tbb::flow_control& fc) -> BlockJob* {
                                              if (next == jobs.size()) {
                                                  fc.stop();
                                                  return nullptr;
                                              }
                                              return &jobs[next++];
                                          }) &
            tbb::make_filter<BlockJob*, BlockJob*>(tbb::filter_mode::parallel,
                                                   [&](BlockJob* j) {
                                                       j->encoded = encode_job(*j, zstd_level);
                                                       return j;
                                                   }) &
            tbb::make_filter<BlockJob*, void>(tbb::filter_mode::serial_in_order, [&](BlockJob* j) {
                writer.add(std::move(j->key), j->type, j->components, j->raw.size(), j->encoded);
                j->encoded = {};  // the encoded bytes are written: free them now
            }));
    jobs.clear();
}

}  // namespace granary::store
