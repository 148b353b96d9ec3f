#pragma once
// Tracks: an optional particle-major copy of a chunk's particle columns, for trajectories of
// scattered particles. The chunk's particles, ascending by ID, in frames of a few particles each
// holding every step of the chunk and every attribute, each frame with its own checksum; so a
// trajectory reads and checks a few kilobytes per particle and chunk instead of a block of every
// brick it lies in (docs/store-format.md §Tracks).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "formats/store/chunk_file.h"
#include "formats/store/step_content.h"
#include "formats/store/trajectories.h"

namespace granary::store {

/// Particles per frame when writing: small, so a scattered selection reads little it does not
/// want; the fences (8 bytes a frame) are what every query reads whole.
inline constexpr std::uint32_t kTrackFrameParticles = 8;
/// The most particles per frame a reader accepts (a damaged directory must not make it allocate).
inline constexpr std::uint32_t kMaxTrackFrameParticles = 65536;

/// The sizes within one chunk's frames. A frame of n particles holds, in order: n IDs (uint64),
/// n × steps presence bytes (1 present, 0 absent), then per attribute n × steps × components
/// float32 values (particle, step, component), then the XXH3 of all that (uint64).
struct TrackShape {
    std::size_t steps = 0;                ///< the chunk's steps
    std::vector<std::size_t> components;  ///< per attribute, position first
    std::size_t frame_particles = kTrackFrameParticles;

    [[nodiscard]] std::size_t particle_bytes() const;
    [[nodiscard]] std::size_t frame_bytes(std::size_t particles) const {
        return particles * particle_bytes() + sizeof(std::uint64_t);
    }
    /// Where attribute `a`'s values start in a frame of `particles` particles.
    [[nodiscard]] std::size_t attribute_offset(std::size_t particles, std::size_t a) const;
    [[nodiscard]] std::size_t frames(std::size_t rows) const {
        return (rows + frame_particles - 1) / frame_particles;
    }
    /// The tracks block's size for a chunk of `rows` particles.
    [[nodiscard]] std::uint64_t block_bytes(std::size_t rows) const;
};

/// Appends the track_fences and tracks blocks of a chunk. `sorted_ids` are its particles,
/// ascending; `slot[s][i]` is the place in sorted_ids of particle i of step s.
void write_tracks(ChunkWriter& writer, const TrackShape& shape,
                  std::span<const std::uint64_t> sorted_ids, const std::vector<StepContent>& steps,
                  const std::vector<std::vector<std::uint32_t>>& slot);

/// What to take from one chunk's tracks into a Trajectories.
struct TrackRequest {
    std::size_t first = 0;                ///< first step wanted, counted within the chunk
    std::size_t count = 0;                ///< steps wanted
    std::size_t out_first = 0;            ///< where the first lands in the Trajectories' steps
    std::vector<std::size_t> attributes;  ///< manifest attribute indices; [0] is position (0)
};

/// A chunk's track blocks, checked against the manifest's rows and steps; both null when the
/// chunk has no tracks.
struct TrackBlocks {
    const BlockEntry* fences = nullptr;
    const BlockEntry* tracks = nullptr;
    TrackShape shape;
    std::size_t rows = 0;

    [[nodiscard]] explicit operator bool() const { return tracks != nullptr; }
};

/// Finds and checks the track blocks of `c` (a chunk of `rows` particles and `chunk_steps`
/// steps whose attributes have `components`, position first). Throws FormatError when they do
/// not fit those.
[[nodiscard]] TrackBlocks find_tracks(const ChunkReader& c, std::vector<std::size_t> components,
                                      std::size_t rows, std::size_t chunk_steps);

/// One frame as read.
struct TrackFrame {
    std::size_t particles = 0;
    std::vector<std::byte> bytes;

    [[nodiscard]] std::uint64_t id(std::size_t j) const;
    [[nodiscard]] const std::uint8_t* presence() const;  ///< particles × steps
};

/// Reads frame `f` and checks it against its checksum and its fence (FormatError naming the
/// chunk, the frame and its particle IDs otherwise).
void read_frame(const ChunkReader& c, const TrackBlocks& blocks,
                std::span<const std::uint64_t> fences, std::size_t f, TrackFrame& frame);

/// Fills `t` (arrays already sized, t.ids ascending) for the request from the chunk's tracks:
/// only the frames that hold t.ids are read, each checked against its checksum.
void read_tracks(const ChunkReader& c, const TrackBlocks& blocks, const TrackRequest& request,
                 Trajectories& t);

}  // namespace granary::store
