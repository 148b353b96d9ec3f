#pragma once
// manifest.json: everything a reader may trust about a store — steps, attributes, chunks with
// their seals, parts and topologies. It is written last, atomically, so a store lists only
// chunks that were complete (schemas/store-manifest.schema.json, docs/store-format.md).

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "formats/store/block_codec.h"
#include "formats/store/chunk_file.h"

namespace granary::store {

inline constexpr std::uint32_t kStoreFormatVersion = 1;
inline constexpr const char* kManifestName = "manifest.json";

/// A per-particle column. The first attribute of every store is "position" (float32 × 3).
struct AttributeInfo {
    std::string name;
    ValueType type = ValueType::float32;
    int components = 1;
    Codec codec = Codec::shuffle_zstd;  ///< preferred; each block records the codec it got
    std::vector<double> min;            ///< per component, over every step (empty: no values)
    std::vector<double> max;
    /// Positions stored to within this absolute error (convert --position-precision); 0: exact.
    double precision = 0.0;
};

struct StepInfo {
    double time = 0.0;
    std::uint64_t particles = 0;
    std::uint32_t chunk = 0;
    std::uint32_t index = 0;  ///< the step's index within its chunk
    /// min x y z, max x y z of the particles (absent when the step has none).
    std::optional<std::array<double, 6>> bounds;
    /// The topology the step's parts use (index into Manifest::topologies), -1 without parts.
    std::int32_t topology = -1;
};

struct ChunkInfo {
    std::string file;  ///< relative to the store folder
    std::uint64_t first_step = 0;
    std::uint64_t steps = 0;
    std::uint64_t rows = 0;  ///< distinct particles over the chunk's steps
    ChunkSeal seal;
};

struct PartElementsInfo {
    std::string type;  ///< EnSight element type name, e.g. "tria3"
    std::uint64_t count = 0;
};

struct PartInfo {
    int number = 0;
    std::string name;
    std::uint64_t nodes = 0;
    std::vector<PartElementsInfo> elements;
};

/// Where one version of the parts' elements is stored, and what it holds.
struct TopologyInfo {
    std::uint32_t chunk = 0;
    std::uint32_t index = 0;  ///< step within the chunk whose blocks hold it
    std::vector<PartInfo> parts;
};

struct PartVariableInfo {
    std::string name;
    int components = 1;
    bool per_element = false;
};

struct IdInfo {
    /// "file" (EnSight IDs), "variable" (from `variable`), "order" or "track".
    std::string source = "file";
    std::string variable;
    std::uint64_t min = 0;
    std::uint64_t max = 0;
    /// Tracking statistics (source "track"): links made, ambiguous, particles born and ended.
    std::uint64_t linked = 0;
    std::uint64_t ambiguous = 0;
    std::uint64_t born = 0;
    std::uint64_t ended = 0;
    /// The tracker's estimate of how many of its links are wrong (absent before issue 13: 0).
    double expected_wrong = 0.0;
};

struct SourceInfo {
    std::string path;
    std::string format;    ///< e.g. "ensight gold"
    std::string encoding;  ///< e.g. "c binary"
};

/// The geometry part whose nodes were taken as the particles (runs without measured data).
struct ParticlePartInfo {
    int number = 0;
    std::string name;
};

struct Manifest {
    std::uint32_t format_version = kStoreFormatVersion;
    std::string generator;
    SourceInfo source;
    /// JSON: source.particle_part; absent for measured particles (and in older stores).
    std::optional<ParticlePartInfo> particle_part;
    std::uint32_t brick_rows = 4096;
    std::uint32_t steps_per_chunk = 8;
    /// Chunks carry tracks, a particle-major copy for trajectories (docs/store-format.md).
    bool tracks = false;
    IdInfo ids;
    std::vector<AttributeInfo> attributes;
    std::vector<PartVariableInfo> part_variables;
    std::vector<TopologyInfo> topologies;
    std::vector<ChunkInfo> chunks;
    std::vector<StepInfo> steps;

    [[nodiscard]] std::uint64_t raw_bytes() const;
    [[nodiscard]] std::uint64_t stored_bytes() const;
    /// The attribute named `name`, or nullptr.
    [[nodiscard]] const AttributeInfo* attribute(const std::string& name) const;
};

/// The manifest as JSON text (2-space indent). Throws ValueError when a name or path is not
/// UTF-8 (JSON text must be).
[[nodiscard]] std::string manifest_to_json(const Manifest& m);
/// Parses and checks a manifest: throws FormatError naming `file` and the JSON path of the
/// first value that is missing, of the wrong type or inconsistent.
[[nodiscard]] Manifest manifest_from_json(std::string_view text, const std::string& file);

[[nodiscard]] Manifest read_manifest(const std::filesystem::path& store);
/// Replaces `store`/manifest.json atomically and durably, as a committed StagedFile.
void write_manifest(const std::filesystem::path& store, const Manifest& m);

}  // namespace granary::store
