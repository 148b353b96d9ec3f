#include "formats/store/track_frames.h"

#include <fmt/format.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>
#include <limits>

#include "core/error.h"

namespace granary::store {
namespace {

constexpr std::uint32_t kAbsent = std::numeric_limits<std::uint32_t>::max();
// Frames are built and written this many at a time (a few megabytes).
constexpr std::size_t kFramesPerPiece = 1024;

template <typename T>
T load(const std::byte* p) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return v;
}

}  // namespace

std::size_t TrackShape::particle_bytes() const {
    std::size_t floats = 0;
    for (const auto c : components) {
        floats += steps * c;
    }
    return sizeof(std::uint64_t) + steps + floats * sizeof(float);
}

std::size_t TrackShape::attribute_offset(std::size_t particles, std::size_t a) const {
    std::size_t at = particles * (sizeof(std::uint64_t) + steps);
    for (std::size_t b = 0; b < a; ++b) {
        at += particles * steps * components[b] * sizeof(float);
    }
    return at;
}

std::uint64_t TrackShape::block_bytes(std::size_t rows) const {
    const std::size_t full = rows / frame_particles;
    const std::size_t rest = rows % frame_particles;
    return std::uint64_t{full} * frame_bytes(frame_particles) + (rest > 0 ? frame_bytes(rest) : 0);
}

void write_tracks(ChunkWriter& writer, const TrackShape& shape,
                  std::span<const std::uint64_t> sorted_ids, const std::vector<StepContent>& steps,
                  const std::vector<std::vector<std::uint32_t>>& slot) {
    const std::size_t R = sorted_ids.size();
    const std::size_t S = shape.steps;
    const std::size_t G = shape.frame_particles;
    const std::size_t A = shape.components.size();
    if (steps.size() != S || slot.size() != S) {
        throw ValueError(fmt::format("tracks of {} steps given {} steps", S, steps.size()));
    }
    // Each step's particle at every place of sorted_ids (kAbsent where it has none).
    std::vector<std::vector<std::uint32_t>> local(S);
    for (std::size_t s = 0; s < S; ++s) {
        local[s].assign(R, kAbsent);
        tbb::parallel_for(std::size_t{0}, slot[s].size(), [&](std::size_t i) {
            local[s][slot[s][i]] = static_cast<std::uint32_t>(i);
        });
    }
    std::vector<std::uint64_t> fences;
    fences.reserve(shape.frames(R));
    for (std::size_t u = 0; u < R; u += G) {
        fences.push_back(sorted_ids[u]);
    }
    writer.add_values<std::uint64_t>({BlockKind::track_fences, 0, 0, ""}, ValueType::uint64, 1,
                                     fences, Codec::raw);

    const std::size_t full_frame = shape.frame_bytes(G);
    writer.add_streamed(
        {BlockKind::tracks, 0, static_cast<std::uint32_t>(G), ""}, ValueType::uint8, 1,
        shape.block_bytes(R), kFramesPerPiece * full_frame,
        [&](std::uint64_t offset, std::span<std::byte> piece) {
            const std::size_t first_frame = static_cast<std::size_t>(offset / full_frame);
            const std::size_t frames = (piece.size() + full_frame - 1) / full_frame;
            tbb::parallel_for(std::size_t{0}, frames, [&](std::size_t k) {
                const std::size_t f = first_frame + k;
                const std::size_t u0 = f * G;
                const std::size_t n = std::min(G, R - u0);
                std::byte* frame = piece.data() + k * full_frame;
                std::memcpy(frame, sorted_ids.data() + u0, n * sizeof(std::uint64_t));
                auto* presence = reinterpret_cast<std::uint8_t*>(frame + n * sizeof(std::uint64_t));
                for (std::size_t j = 0; j < n; ++j) {
                    for (std::size_t s = 0; s < S; ++s) {
                        presence[j * S + s] = local[s][u0 + j] != kAbsent ? 1 : 0;
                    }
                }
                for (std::size_t a = 0; a < A; ++a) {
                    const std::size_t nc = shape.components[a];
                    std::byte* values = frame + shape.attribute_offset(n, a);
                    for (std::size_t j = 0; j < n; ++j) {
                        for (std::size_t s = 0; s < S; ++s) {
                            std::byte* dst = values + ((j * S + s) * nc) * sizeof(float);
                            const auto i = local[s][u0 + j];
                            if (i == kAbsent) {
                                std::memset(dst, 0, nc * sizeof(float));
                                continue;
                            }
                            const auto& p = steps[s].particles;
                            const auto& src = a == 0 ? p.position : p.attributes[a - 1];
                            std::memcpy(dst, src.data() + i * nc, nc * sizeof(float));
                        }
                    }
                }
                const std::size_t body = n * shape.particle_bytes();
                const auto hash = checksum(std::span<const std::byte>(frame, body));
                std::memcpy(frame + body, &hash, sizeof hash);
            });
        });
}

TrackBlocks find_tracks(const ChunkReader& c, std::vector<std::size_t> components, std::size_t rows,
                        std::size_t chunk_steps) {
    TrackBlocks out;
    out.fences = c.find({BlockKind::track_fences, 0, 0, ""});
    // The tracks block's index is its frame size, so no find(): entries are sorted by kind and
    // tracks is the last kind.
    for (auto it = c.entries().rbegin(); it != c.entries().rend(); ++it) {
        if (it->key.kind == BlockKind::tracks) {
            out.tracks = &*it;
            break;
        }
        if (it->key.kind < BlockKind::tracks) {
            break;
        }
    }
    if (out.fences == nullptr && out.tracks == nullptr) {
        return out;
    }
    if (out.fences == nullptr || out.tracks == nullptr) {
        throw FormatError(c.path().string(), std::nullopt, std::nullopt,
                          "the chunk has one of the track blocks but not the other");
    }
    out.rows = rows;
    auto& shape = out.shape;
    shape.components = std::move(components);
    shape.frame_particles = out.tracks->key.index;
    shape.steps = chunk_steps;
    if (shape.frame_particles == 0 || shape.frame_particles > kMaxTrackFrameParticles) {
        throw FormatError(c.path().string(), std::nullopt, out.tracks->offset,
                          fmt::format("tracks of {} particles a frame (1 to {} expected)",
                                      shape.frame_particles, kMaxTrackFrameParticles));
    }
    if (out.tracks->stored_size != shape.block_bytes(rows)) {
        throw FormatError(
            c.path().string(), std::nullopt, out.tracks->offset,
            fmt::format("a tracks block of {} bytes, expected {} for {} particles "
                        "over {} steps",
                        out.tracks->stored_size, shape.block_bytes(rows), rows, shape.steps));
    }
    if (out.fences->type != ValueType::uint64 || out.fences->values() != shape.frames(rows)) {
        throw FormatError(c.path().string(), std::nullopt, out.fences->offset,
                          fmt::format("{} track fences for {} particles in frames of {}",
                                      out.fences->values(), rows, shape.frame_particles));
    }
    return out;
}

std::uint64_t TrackFrame::id(std::size_t j) const {
    return load<std::uint64_t>(bytes.data() + j * sizeof(std::uint64_t));
}

const std::uint8_t* TrackFrame::presence() const {
    return reinterpret_cast<const std::uint8_t*>(bytes.data() + particles * sizeof(std::uint64_t));
}

void read_frame(const ChunkReader& c, const TrackBlocks& blocks,
                std::span<const std::uint64_t> fences, std::size_t f, TrackFrame& frame) {
    const auto& shape = blocks.shape;
    const std::size_t G = shape.frame_particles;
    const std::size_t total = fences.size();
    if (f >= total || total != shape.frames(blocks.rows)) {
        throw ValueError(fmt::format("track frame {} of {}", f, total));
    }
    const std::uint64_t at = std::uint64_t{f} * shape.frame_bytes(G);
    const std::size_t n = std::min(G, blocks.rows - f * G);  // the last may hold fewer
    frame.particles = n;
    frame.bytes.resize(shape.frame_bytes(n));
    c.read_range(*blocks.tracks, at, frame.bytes);
    const std::size_t body = frame.bytes.size() - sizeof(std::uint64_t);
    if (checksum(std::span<const std::byte>(frame.bytes.data(), body)) !=
        load<std::uint64_t>(frame.bytes.data() + body)) {
        throw FormatError(
            c.path().string(), std::nullopt, blocks.tracks->offset + at,
            fmt::format("tracks frame {} (particle IDs {} to {}) fails its "
                        "checksum: the file is damaged",
                        f, fences[f], f + 1 < total ? fences[f + 1] - 1 : frame.id(n - 1)));
    }
    if (frame.id(0) != fences[f]) {
        throw FormatError(c.path().string(), std::nullopt, blocks.tracks->offset + at,
                          fmt::format("tracks frame {} starts with ID {}, the fences say {}", f,
                                      frame.id(0), fences[f]));
    }
}

void read_tracks(const ChunkReader& c, const TrackBlocks& blocks, const TrackRequest& request,
                 Trajectories& t) {
    const auto& shape = blocks.shape;
    if (request.first + request.count > shape.steps) {
        throw ValueError(fmt::format("tracks of {} steps, steps {} to {} asked for", shape.steps,
                                     request.first, request.first + request.count - 1));
    }
    const auto fences = c.read_values<std::uint64_t>(*blocks.fences);

    // The wanted particles by frame: (frame, first index into t.ids), t.ids being sorted.
    std::vector<std::pair<std::size_t, std::size_t>> frames;
    for (std::size_t p = 0; p < t.ids.size(); ++p) {
        const auto it = std::upper_bound(fences.begin(), fences.end(), t.ids[p]);
        if (it == fences.begin()) {
            continue;
        }
        const auto f = static_cast<std::size_t>(it - fences.begin() - 1);
        if (frames.empty() || frames.back().first != f) {
            frames.emplace_back(f, p);
        }
    }
    const std::size_t S = shape.steps;
    tbb::enumerable_thread_specific<TrackFrame> buffers;
    tbb::parallel_for(std::size_t{0}, frames.size(), [&](std::size_t k) {
        const auto [f, begin] = frames[k];
        const std::size_t end = k + 1 < frames.size() ? frames[k + 1].second : t.ids.size();
        auto& frame = buffers.local();
        read_frame(c, blocks, fences, f, frame);
        const std::size_t n = frame.particles;
        const auto* presence = frame.presence();
        std::size_t j = 0;
        for (std::size_t p = begin; p < end; ++p) {
            while (j < n && frame.id(j) < t.ids[p]) {
                ++j;
            }
            if (j == n || frame.id(j) != t.ids[p]) {
                continue;  // not in this chunk
            }
            for (std::size_t s = 0; s < request.count; ++s) {
                t.present[t.at(p, request.out_first + s)] = presence[j * S + request.first + s];
            }
            for (std::size_t w = 0; w < request.attributes.size(); ++w) {
                const std::size_t a = request.attributes[w];
                const std::size_t nc = shape.components[a];
                const std::byte* src = frame.bytes.data() + shape.attribute_offset(n, a) +
                                       (j * S + request.first) * nc * sizeof(float);
                float* out = w == 0 ? t.position.data() : t.attributes[w - 1].data();
                std::memcpy(out + nc * t.at(p, request.out_first), src,
                            request.count * nc * sizeof(float));
            }
        }
    });
}

}  // namespace granary::store
