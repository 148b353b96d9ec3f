#include "formats/store/block_jobs.h"

#include <tbb/parallel_for.h>

namespace granary::store {
namespace {

EncodedBlock encode_job(const BlockJob& j, int level) {
    if (j.prediction) {
        // A block whose every value is the same is smaller and faster stored once.
        if (auto b = encode_block(j.raw, 4, Codec::raw, level); b.codec == Codec::constant) {
            return b;
        }
        const auto values = std::span<const float>(
            reinterpret_cast<const float*>(j.raw.data()), j.raw.size() / sizeof(float));
        if (auto b =
                encode_predicted(values, j.components, *j.prediction, j.predicted_codec, level)) {
            return std::move(*b);
        }
    }
    return encode_block(j.raw, value_size(j.type), j.codec, level, j.components);
}

}  // namespace

void encode_and_write(std::vector<BlockJob>& jobs, ChunkWriter& writer, int zstd_level) {
    tbb::parallel_for(std::size_t{0}, jobs.size(),
                      [&](std::size_t i) { jobs[i].encoded = encode_job(jobs[i], zstd_level); });
    for (auto& j : jobs) {
        writer.add(std::move(j.key), j.type, j.components, j.raw.size(), j.encoded);
    }
    jobs.clear();
}

}  // namespace granary::store
