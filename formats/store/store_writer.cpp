#include "formats/store/store_writer.h"

#include <fmt/format.h>

#include <cmath>

#include <algorithm>

#include "core/error.h"
#include "core/log.h"
#include "core/stale_staging.h"

namespace granary::store {
namespace {

// The store's lock, taken at once or (WhenLocked::wait) after its holder is done.
FileLock lock_store(const std::filesystem::path& store, WhenLocked when_locked) {
    const auto path = store / kLockName;
    if (auto lock = FileLock::acquire(path, false)) {
        return std::move(*lock);
    }
    const auto holder = FileLock::holder(path);
    const auto who = holder > 0 ? fmt::format("another process (pid {})", holder)
                                : std::string("another process");
    if (when_locked == WhenLocked::fail) {
        throw IoError(fmt::format(
            "store '{}' is being written by {}; run this again when it has finished, or pass "
            "--wait to wait for it",
            store.string(), who));
    }
    log::info("store '{}' is being written by {}; waiting for it to finish", store.string(), who);
    return std::move(*FileLock::acquire(path, true));
}

// What killed writers of `store` left: staging beside it and temporaries inside it whose
// process is gone, and chunks that were put in place but never listed. Only safe under the
// store's lock: an unlisted chunk may be one that the lock's holder is about to list.
void remove_leftovers(const std::filesystem::path& store, const Manifest& m) {
    const auto parent =
        store.parent_path().empty() ? std::filesystem::path(".") : store.parent_path();
    remove_stale_staging(parent, store.filename().string());
    remove_stale_staging(store);
    remove_stale_staging(store / "chunks");
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(store / "chunks", ec)) {
        const auto file_name = e.path().filename().string();
        const auto name = "chunks/" + file_name;
        const bool listed = std::any_of(m.chunks.begin(), m.chunks.end(),
                                        [&](const ChunkInfo& c) { return c.file == name; });
        if (!listed && !parse_staging_name(file_name)) {
            std::filesystem::remove(e.path(), ec);
            log::info("removed '{}', a chunk the manifest never listed", e.path().string());
        }
    }
}

}  // namespace

std::string chunk_file_name(std::size_t number) {
    return fmt::format("chunks/c{:06}.gch", number);
}

StoreWriter::StoreWriter(std::filesystem::path path, Manifest header, const StoreOptions& options,
                         bool replace, WhenLocked when_locked)
    : path_(std::move(path)),
      staged_(std::make_unique<StagedDirectory>(path_, replace)),
      manifest_(std::move(header)) {
    if (replace && std::filesystem::is_directory(path_)) {
        // Not while another process appends to the store that this one replaces.
        lock_.emplace(lock_store(path_, when_locked));
    }
    if (options.brick_rows == 0 || options.steps_per_chunk == 0) {
        throw ValueError("brick rows and steps per chunk must be positive");
    }
    if (manifest_.attributes.empty() || manifest_.attributes[0].name != "position" ||
        manifest_.attributes[0].components != 3) {
        throw ValueError("a store's first attribute is position, float32 x 3");
    }
    manifest_.brick_rows = options.brick_rows;
    manifest_.steps_per_chunk = options.steps_per_chunk;
    manifest_.tracks = options.tracks;
    zstd_level_ = options.zstd_level;
    predicted_codec_ = options.predicted_codec;
    compact_index_ = options.compact_index;
    if (options.position_precision < 0.0 || !std::isfinite(options.position_precision)) {
        throw ValueError(fmt::format("a position precision of {} m", options.position_precision));
    }
    manifest_.attributes[0].precision = options.position_precision;
    manifest_.chunks.clear();
    manifest_.steps.clear();
    manifest_.topologies.clear();
    // Names that cannot be written (not UTF-8) are refused now, not after every chunk.
    (void)manifest_to_json(manifest_);
    std::filesystem::create_directories(staged_->path() / "chunks");
}

StoreWriter StoreWriter::append(const std::filesystem::path& path, WhenLocked when_locked) {
    if (!std::filesystem::exists(path / kManifestName)) {
        (void)read_manifest(path);  // says why it is not a store; no lock file is made in it
    }
    StoreWriter w;
    w.path_ = path;
    w.lock_.emplace(lock_store(path, when_locked));
    // Read under the lock: what the previous writer listed last.
    w.manifest_ = read_manifest(path);
    w.appending_ = true;
    remove_leftovers(path, w.manifest_);
    return w;
}

StoreWriter::StoreWriter(StoreWriter&&) noexcept = default;
StoreWriter& StoreWriter::operator=(StoreWriter&&) noexcept = default;
StoreWriter::~StoreWriter() = default;

std::filesystem::path StoreWriter::folder() const {
    return staged_ ? staged_->path() : path_;
}

ChunkBuilder StoreWriter::start_chunk(std::size_t number) const {
    ChunkLayout layout;
    layout.brick_rows = manifest_.brick_rows;
    layout.attributes = manifest_.attributes;
    layout.part_variables = manifest_.part_variables;
    layout.tracks = manifest_.tracks;
    layout.zstd_level = zstd_level_;
    layout.predicted_codec = predicted_codec_;
    layout.compact_index = compact_index_;
    layout.velocity_attribute = velocity_attribute_;
    return ChunkBuilder(folder() / chunk_file_name(number), std::move(layout));
}

BuiltChunk StoreWriter::finish_chunk(std::size_t number, ChunkBuilder builder) const {
    auto built = builder.finish();
    built.info.file = chunk_file_name(number);
    return built;
}

BuiltChunk StoreWriter::build(std::size_t number, const std::vector<StepContent>& steps,
                              const std::vector<bool>& topology_here) const {
    if (steps.empty() || topology_here.size() != steps.size()) {
        throw ValueError("a chunk needs at least one step and a topology flag per step");
    }
    auto builder = start_chunk(number);
    for (std::size_t s = 0; s < steps.size(); ++s) {
        builder.add(steps[s], topology_here[s]);
    }
    return finish_chunk(number, std::move(builder));
}

void StoreWriter::predict_positions_from(const std::string& attribute) {
    for (std::size_t a = 1; a < manifest_.attributes.size(); ++a) {
        if (manifest_.attributes[a].name == attribute && manifest_.attributes[a].components == 3) {
            velocity_attribute_ = a;
            return;
        }
    }
    throw ValueError(
        fmt::format("the store has no 3-component attribute '{}' to predict "
                    "positions with",
                    attribute));
}

void StoreWriter::commit(BuiltChunk chunk) {
    const auto number = static_cast<std::uint32_t>(manifest_.chunks.size());
    if (chunk.info.file != chunk_file_name(number)) {
        throw ValueError(fmt::format("chunk '{}' committed where chunk {} was expected",
                                     chunk.info.file, number));
    }
    chunk.info.first_step = manifest_.steps.size();
    std::int32_t topology = manifest_.steps.empty() ? -1 : manifest_.steps.back().topology;
    for (std::size_t i = 0; i < chunk.steps.size(); ++i) {
        auto s = chunk.steps[i];
        s.chunk = number;
        if (!chunk.topology_parts[i].empty()) {
            manifest_.topologies.push_back(
                {number, static_cast<std::uint32_t>(i), std::move(chunk.topology_parts[i])});
            topology = static_cast<std::int32_t>(manifest_.topologies.size() - 1);
        }
        s.topology = topology;
        manifest_.steps.push_back(s);
    }
    if (!manifest_.topologies.empty() && manifest_.topologies.back().chunk == number) {
        (void)manifest_to_json(manifest_);  // part names must be writable too
    }
    for (std::size_t a = 0; a < manifest_.attributes.size() && a < chunk.min.size(); ++a) {
        auto& info = manifest_.attributes[a];
        if (chunk.min[a].empty()) {
            continue;
        }
        if (info.min.empty()) {
            info.min = chunk.min[a];
            info.max = chunk.max[a];
            continue;
        }
        for (std::size_t c = 0; c < info.min.size() && c < chunk.min[a].size(); ++c) {
            info.min[c] = std::min(info.min[c], chunk.min[a][c]);
            info.max[c] = std::max(info.max[c], chunk.max[a][c]);
        }
    }
    if (chunk.info.rows > 0) {
        const bool first = manifest_.chunks.empty() ||
                           std::all_of(manifest_.chunks.begin(), manifest_.chunks.end(),
                                       [](const ChunkInfo& c) { return c.rows == 0; });
        manifest_.ids.min = first ? chunk.id_min : std::min(manifest_.ids.min, chunk.id_min);
        manifest_.ids.max = first ? chunk.id_max : std::max(manifest_.ids.max, chunk.id_max);
    }
    manifest_.chunks.push_back(std::move(chunk.info));
    if (appending_) {
        write_manifest(path_, manifest_);
    }
}

void StoreWriter::set_tracking_stats(std::uint64_t linked, std::uint64_t ambiguous,
                                     std::uint64_t born, std::uint64_t ended,
                                     double expected_wrong) {
    manifest_.ids.linked = linked;
    manifest_.ids.ambiguous = ambiguous;
    manifest_.ids.born = born;
    manifest_.ids.ended = ended;
    manifest_.ids.expected_wrong = expected_wrong;
}

void StoreWriter::finish() {
    write_manifest(folder(), manifest_);
    if (staged_) {
        staged_->commit();
        staged_.reset();
    }
}

}  // namespace granary::store
