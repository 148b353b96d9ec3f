#include "formats/store/store_reader.h"

#include <fmt/format.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>
#include <limits>

#include "core/error.h"
#include "core/huge_pages.h"
#include "formats/store/brick_columns.h"
#include "formats/store/chunk_builder.h"
#include "formats/store/track_frames.h"

namespace granary::store {

struct Store::ChunkIndex {
    std::vector<std::uint64_t> row_ids;  ///< the ID of every row of the chunk
};

struct Store::ColumnCache {
    struct Brick {
        explicit Brick(BrickColumns c) : columns(std::move(c)) {}
        std::mutex mutex;  // one thread decodes a brick's chain at a time
        BrickColumns columns;
    };
    std::size_t chunk = 0;
    std::shared_ptr<const ChunkReader> reader;
    bool predicted = false;  // else every block decodes alone, straight into the output
    std::vector<std::unique_ptr<Brick>> bricks;
};

namespace {

bool meets(const float* b, const Box& box) {
    for (int a = 0; a < 3; ++a) {
        if (b[a] > box[a + 3] || b[a + 3] < box[a]) {
            return false;
        }
    }
    return true;
}

// The step's presence flags, one per row; empty when every row is present.
std::vector<std::uint8_t> read_presence(const ChunkReader& c, std::uint32_t step,
                                        std::size_t rows) {
    std::vector<std::uint8_t> presence;
    if (const auto* e = c.find({BlockKind::presence, step, 0, ""})) {
        presence = c.read_values<std::uint8_t>(*e);
        if (presence.size() != rows) {
            throw FormatError(c.path().string(), std::nullopt, e->offset,
                              "the presence block does not cover every row");
        }
    }
    return presence;
}

// Copies `steps` samples of `nc` floats, `stride` floats apart in `src`, to adjacent places in
// `dst`. Fixed widths for positions/vectors and scalars: a call to memmove per value was a third
// of all the time of a trajectory read.
void gather_steps(const float* src, std::size_t stride, std::size_t steps, std::size_t nc,
                  float* dst) {
    switch (nc) {
        case 1:
            for (std::size_t s = 0; s < steps; ++s) {
                dst[s] = src[s * stride];
            }
            return;
        case 3:
            for (std::size_t s = 0; s < steps; ++s) {
                dst[3 * s] = src[s * stride];
                dst[3 * s + 1] = src[s * stride + 1];
                dst[3 * s + 2] = src[s * stride + 2];
            }
            return;
        default:
            for (std::size_t s = 0; s < steps; ++s) {
                for (std::size_t k = 0; k < nc; ++k) {
                    dst[nc * s + k] = src[s * stride + k];
                }
            }
    }
}

// The values of a block: read in place from the mapped chunk when stored raw (a lookup then
// touches only the pages it searches), else decoded.
template <typename T>
class ValuesOf {
  public:
    ValuesOf(const ChunkReader& c, const BlockEntry& e) {
        if (e.codec == Codec::raw) {
            bytes_ = c.stored_bytes(e);
        } else {
            decoded_ = c.read_values<T>(e);
            bytes_ = std::as_bytes(std::span<const T>(decoded_));
        }
        size_ = bytes_.size() / sizeof(T);
    }
    [[nodiscard]] std::size_t size() const { return size_; }
    T operator[](std::size_t i) const {
        T v;
        std::memcpy(&v, bytes_.data() + i * sizeof(T), sizeof(T));  // blocks are not aligned
        return v;
    }
    /// The first index at or after `from` whose value is not less than `v`.
    [[nodiscard]] std::size_t lower_bound(std::size_t from, T v) const {
        std::size_t lo = from;
        std::size_t hi = size_;
        while (lo < hi) {
            const std::size_t mid = lo + (hi - lo) / 2;
            if ((*this)[mid] < v) {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        return lo;
    }

  private:
    std::vector<T> decoded_;
    std::span<const std::byte> bytes_;
    std::size_t size_ = 0;
};

// Sorts (particle, row) pairs by row: by a pass over the rows when most rows are wanted (every
// particle's pathline), by a sort when few are.
void order_by_row(std::vector<std::pair<std::size_t, std::uint32_t>>& wanted, std::size_t rows) {
    if (wanted.size() * 16 < rows) {
        std::sort(wanted.begin(), wanted.end(),
                  [](const auto& a, const auto& b) { return a.second < b.second; });
        return;
    }
    constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
    std::vector<std::size_t> particle_of_row(rows, kNone);
    for (const auto& [particle, row] : wanted) {
        particle_of_row[row] = particle;
    }
    wanted.clear();
    for (std::size_t row = 0; row < rows; ++row) {
        if (particle_of_row[row] != kNone) {
            wanted.emplace_back(particle_of_row[row], static_cast<std::uint32_t>(row));
        }
    }
}

// The manifest indices of `columns` (pointers into its attributes).
std::vector<std::size_t> indices_of(const std::vector<const AttributeInfo*>& columns,
                                    const Manifest& m) {
    std::vector<std::size_t> out;
    out.reserve(columns.size());
    for (const auto* column : columns) {
        out.push_back(static_cast<std::size_t>(column - m.attributes.data()));
    }
    return out;
}

bool inside(const float* p, const Box& box) {
    for (int a = 0; a < 3; ++a) {
        if (!(p[a] >= box[a] && p[a] <= box[a + 3])) {
            return false;
        }
    }
    return true;
}

}  // namespace

Store Store::open(const std::filesystem::path& path) {
    Store s;
    s.path_ = path;
    s.manifest_ = read_manifest(path);
    return s;
}

Store::Store(Store&& o) noexcept
    : path_(std::move(o.path_)),
      manifest_(std::move(o.manifest_)),
      chunks_(std::move(o.chunks_)),
      last_index_(std::move(o.last_index_)),
      last_columns_(std::move(o.last_columns_)),
      keep_decoded_(o.keep_decoded_.load()) {}

Store& Store::operator=(Store&& o) noexcept {
    path_ = std::move(o.path_);
    manifest_ = std::move(o.manifest_);
    chunks_ = std::move(o.chunks_);
    last_index_ = std::move(o.last_index_);
    last_columns_ = std::move(o.last_columns_);
    keep_decoded_.store(o.keep_decoded_.load());
    return *this;
}

Store::~Store() = default;

std::vector<std::string> Store::attribute_names(const std::vector<std::string>& names) const {
    std::vector<std::string> out;
    if (names.empty()) {
        for (std::size_t a = 1; a < manifest_.attributes.size(); ++a) {
            out.push_back(manifest_.attributes[a].name);
        }
        return out;
    }
    for (const auto& n : names) {
        if (n == "position") {
            continue;
        }
        if (manifest_.attribute(n) == nullptr) {
            std::string valid;
            for (const auto& a : manifest_.attributes) {
                valid += (valid.empty() ? "" : ", ") + a.name;
            }
            throw ValueError(fmt::format("the store has no attribute '{}'; it has: {}", n, valid));
        }
        out.push_back(n);
    }
    return out;
}

std::shared_ptr<const ChunkReader> Store::chunk(std::size_t number) const {
    const std::lock_guard lock(mutex_);
    for (std::size_t i = 0; i < chunks_.size(); ++i) {
        if (chunks_[i].first == number) {
            auto hit = chunks_[i];
            chunks_.erase(chunks_.begin() + static_cast<std::ptrdiff_t>(i));
            chunks_.push_back(hit);
            return hit.second;
        }
    }
    const auto& info = manifest_.chunks.at(number);
    auto reader = std::make_shared<const ChunkReader>(path_ / info.file, info.seal);
    if (chunks_.size() >= kOpenChunks) {
        chunks_.erase(chunks_.begin());  // readers still in use elsewhere stay open until done
    }
    chunks_.emplace_back(number, reader);
    return reader;
}

const BlockEntry& Store::entry(const ChunkReader& c, const BlockKey& key, std::size_t step) const {
    const auto* e = c.find(key);
    if (e == nullptr) {
        throw FormatError(c.path().string(), std::nullopt, std::nullopt,
                          fmt::format("step {}: the chunk has no {} block '{}' (index {})", step,
                                      block_kind_name(key.kind), key.name, key.index));
    }
    return *e;
}

std::shared_ptr<Store::ColumnCache> Store::column_cache(
    std::size_t number, const std::shared_ptr<const ChunkReader>& reader) const {
    std::lock_guard lock(mutex_);
    if (last_columns_ && last_columns_->chunk == number && last_columns_->reader == reader) {
        return last_columns_;
    }
    auto cache = std::make_shared<ColumnCache>();
    cache->chunk = number;
    cache->reader = reader;
    cache->predicted = has_predicted_blocks(*reader);
    const std::size_t R = manifest_.chunks[number].rows;
    const std::size_t B = manifest_.brick_rows;
    if (cache->predicted) {
        for (std::size_t first = 0, b = 0; first < R; first += B, ++b) {
            cache->bricks.push_back(std::make_unique<ColumnCache::Brick>(
                BrickColumns(*reader, manifest_.attributes, static_cast<std::uint32_t>(b),
                             std::min(B, R - first))));
        }
    }
    last_columns_ = cache;
    return cache;
}

void Store::release_decoded() const {
    std::shared_ptr<ColumnCache> dropped;
    {
        std::lock_guard lock(mutex_);
        dropped = std::move(last_columns_);
    }
}

void Store::keep_decoded(bool keep) const {
    keep_decoded_.store(keep, std::memory_order_relaxed);
}

void Store::read_column(ColumnCache& cache, std::size_t attribute, std::uint32_t step,
                        std::uint32_t brick, std::span<float> out,
                        std::span<const std::uint32_t> rows) const {
    const auto& c = *cache.reader;
    if (!cache.predicted) {
        const auto& e =
            entry(c, {BlockKind::column, step, brick, manifest_.attributes[attribute].name},
                  manifest_.chunks[cache.chunk].first_step + step);
        if (e.raw_size != out.size_bytes()) {
            throw FormatError(c.path().string(), std::nullopt, e.offset,
                              fmt::format("column '{}' brick {}: {} bytes, expected {}",
                                          manifest_.attributes[attribute].name, brick, e.raw_size,
                                          out.size_bytes()));
        }
        if (rows.empty()) {
            c.read(e, std::as_writable_bytes(out));
        } else {
            c.read_rows(e, std::as_writable_bytes(out), rows);
        }
        return;
    }
    if (brick >= cache.bricks.size()) {
        throw FormatError(
            c.path().string(), std::nullopt, std::nullopt,
            fmt::format("brick {} of a chunk of {} bricks", brick, cache.bricks.size()));
    }
    auto& b = *cache.bricks[brick];
    std::lock_guard lock(b.mutex);
    const auto values = b.columns.at(attribute, step);
    if (values.size() != out.size()) {
        throw FormatError(
            c.path().string(), std::nullopt, std::nullopt,
            fmt::format("column '{}' brick {}: {} values, expected {}",
                        manifest_.attributes[attribute].name, brick, values.size(), out.size()));
    }
    std::copy(values.begin(), values.end(), out.begin());
}

std::shared_ptr<const Store::ChunkIndex> Store::row_ids(std::size_t number) const {
    {
        const std::lock_guard lock(mutex_);
        if (last_index_.second && last_index_.first == number) {
            return last_index_.second;
        }
    }
    const auto c_reader = chunk(number);
    const auto& c = *c_reader;
    const auto rows = manifest_.chunks.at(number).rows;
    const std::size_t B = manifest_.brick_rows;
    const std::size_t blocks = (rows + B - 1) / B;
    // The manifest has no checksum: its row count must match the directory before it sizes
    // anything.
    std::uint64_t listed = 0;
    std::size_t id_blocks = 0;
    for (const auto& e : c.entries()) {
        if (e.key.kind == BlockKind::row_ids) {
            listed += e.values();
            ++id_blocks;
        }
    }
    if (listed != rows || id_blocks != blocks) {
        throw FormatError(c.path().string(), std::nullopt, std::nullopt,
                          fmt::format("the chunk's row IDs hold {} IDs in {} blocks, the "
                                      "manifest lists {} rows",
                                      listed, id_blocks, rows));
    }
    auto index = std::make_shared<ChunkIndex>();
    resize_large(index->row_ids, rows);
    tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
        const auto& e = entry(c, {BlockKind::row_ids, 0, static_cast<std::uint32_t>(b), ""}, 0);
        const std::size_t n = std::min<std::size_t>(rows, (b + 1) * B) - b * B;
        if (e.values() != n) {
            throw FormatError(
                c.path().string(), std::nullopt, e.offset,
                fmt::format("row ID block {} holds {} IDs, its brick {} rows", b, e.values(), n));
        }
        c.read(e, std::as_writable_bytes(std::span(index->row_ids).subspan(b * B, n)));
    });
    const std::lock_guard lock(mutex_);
    last_index_ = {number, index};
    return index;
}

ParticleStep Store::read_step(std::size_t step, const std::vector<std::string>& attributes,
                              const std::optional<Box>& box) const {
    ParticleStep p;
    read_step_into(step, attributes, box, p);
    return p;
}

// What one step's read needs of its chunk: sizes, the spatial index's choice of bricks, the
// columns asked for (position first) and where the manifest has them.
struct Store::StepRead {
    std::size_t step = 0;
    const StepInfo* info = nullptr;
    std::shared_ptr<const ChunkReader> reader;
    std::size_t rows = 0;        // R: the chunk's rows
    std::size_t brick_rows = 0;  // B
    std::size_t bricks = 0;
    std::vector<std::uint8_t> presence;  // empty: every row present
    std::vector<std::size_t> chosen;     // bricks with particles (meeting the box)
    std::vector<const AttributeInfo*> columns;
    std::vector<std::size_t> attribute_index;
    std::shared_ptr<ColumnCache> cache;
    [[nodiscard]] std::size_t rows_of(std::size_t b) const {
        return std::min(rows, (b + 1) * brick_rows) - b * brick_rows;
    }
};

Store::StepRead Store::plan_step_read(std::size_t step, const std::vector<std::string>& names,
                                      const std::optional<Box>& box) const {
    StepRead r;
    r.step = step;
    r.info = &manifest_.steps[step];
    r.reader = chunk(r.info->chunk);
    const auto& c = *r.reader;
    r.rows = manifest_.chunks[r.info->chunk].rows;
    r.brick_rows = manifest_.brick_rows;
    r.bricks = (r.rows + r.brick_rows - 1) / r.brick_rows;
    const auto si = r.info->index;
    r.presence = read_presence(c, si, r.rows);
    const auto counts =
        c.read_values<std::uint32_t>(entry(c, {BlockKind::brick_counts, si, 0, ""}, step));
    std::vector<float> bounds;
    if (box) {
        bounds = c.read_values<float>(entry(c, {BlockKind::brick_bounds, si, 0, ""}, step));
    }
    if (counts.size() != r.bricks || (box && bounds.size() != 6 * r.bricks)) {
        throw FormatError(
            c.path().string(), std::nullopt, std::nullopt,
            fmt::format("step {}: the spatial index does not match {} bricks", step, r.bricks));
    }
    for (std::size_t b = 0; b < r.bricks; ++b) {
        if (counts[b] > 0 && (!box || meets(bounds.data() + 6 * b, *box))) {
            r.chosen.push_back(b);
        }
    }
    r.columns = {&manifest_.attributes[0]};
    for (const auto& n : names) {
        r.columns.push_back(manifest_.attribute(n));
    }
    r.attribute_index = indices_of(r.columns, manifest_);
    r.cache = column_cache(r.info->chunk, r.reader);
    return r;
}

void Store::read_step_into(std::size_t step, const std::vector<std::string>& attributes,
                           const std::optional<Box>& box, ParticleStep& p) const {
    if (step >= manifest_.steps.size()) {
        throw ValueError(fmt::format("step {} is out of range: the store has {} steps", step,
                                     manifest_.steps.size()));
    }
    const auto names = attribute_names(attributes);
    const auto& info = manifest_.steps[step];
    with_context(
        fmt::format("reading step {} (t = {}) of store '{}'", step, info.time, path_.string()),
        [&] {
            const auto r = plan_step_read(step, names, box);
            p.time = info.time;
            p.attributes.resize(names.size());
            if (!box && r.presence.empty()) {
                read_every_row(r, p);
            } else {
                read_chosen_rows(r, box, p);
            }
        });
}

// Every row present and wanted: each block decodes straight into the output, the row IDs too.
void Store::read_every_row(const StepRead& r, ParticleStep& p) const {
    const auto& c = *r.reader;
    const std::size_t R = r.rows;
    const std::size_t B = r.brick_rows;
    // Huge pages: a fresh process faults these in at a tenth of copying speed.
    resize_large(p.ids, R);
    resize_large(p.position, 3 * R);
    for (std::size_t a = 0; a + 1 < r.columns.size(); ++a) {
        resize_large(p.attributes[a], R * static_cast<std::size_t>(r.columns[a + 1]->components));
    }
    const std::size_t jobs_per_brick = r.columns.size() + 1;
    // Without keeping, a brick's columns go once all of them are taken (a position's decode
    // reads the velocity's of the same brick).
    const bool drop = !keep_decoded_.load(std::memory_order_relaxed) && !r.cache->bricks.empty();
    std::vector<std::atomic<std::size_t>> taken(drop ? r.bricks : 0);
    tbb::parallel_for(std::size_t{0}, r.bricks * jobs_per_brick, [&](std::size_t job) {
        const std::size_t b = job / jobs_per_brick;
        const std::size_t n = r.rows_of(b);
        if (job % jobs_per_brick == r.columns.size()) {
            const auto& e =
                entry(c, {BlockKind::row_ids, 0, static_cast<std::uint32_t>(b), ""}, r.step);
            if (e.values() != n) {
                throw FormatError(c.path().string(), std::nullopt, e.offset,
                                  fmt::format("row ID block {} holds {} IDs, its brick {} rows", b,
                                              e.values(), n));
            }
            c.read(e, std::as_writable_bytes(std::span(p.ids).subspan(b * B, n)));
            return;
        }
        const std::size_t a = job % jobs_per_brick;
        const auto nc = static_cast<std::size_t>(r.columns[a]->components);
        auto& out = a == 0 ? p.position : p.attributes[a - 1];
        read_column(*r.cache, r.attribute_index[a], r.info->index, static_cast<std::uint32_t>(b),
                    std::span<float>(out.data() + b * B * nc, n * nc));
        if (drop && taken[b].fetch_add(1) + 1 == r.columns.size()) {
            auto& brick = *r.cache->bricks[b];
            std::lock_guard lock(brick.mutex);
            brick.columns.release();
        }
    });
    if (R != r.info->particles) {
        throw FormatError(c.path().string(), std::nullopt, std::nullopt,
                          fmt::format("step {} holds {} particles, the manifest lists {}", r.step,
                                      R, r.info->particles));
    }
}

// Per chosen brick: the rows kept (present, inside the box) and their values.
struct Store::BrickPiece {
    std::vector<std::uint32_t> rows;
    std::vector<std::vector<float>> values;
};

Store::BrickPiece Store::read_piece(const StepRead& r, std::size_t b,
                                    const std::optional<Box>& box) const {
    const std::size_t first = b * r.brick_rows;
    const std::size_t n = r.rows_of(b);
    BrickPiece piece;
    std::vector<std::vector<float>> decoded(r.columns.size());
    for (std::size_t a = 0; a < r.columns.size(); ++a) {
        const auto nc = static_cast<std::size_t>(r.columns[a]->components);
        decoded[a].resize(n * nc);
        read_column(*r.cache, r.attribute_index[a], r.info->index, static_cast<std::uint32_t>(b),
                    decoded[a]);
    }
    for (std::size_t k = 0; k < n; ++k) {
        if ((r.presence.empty() || r.presence[first + k] != 0) &&
            (!box || inside(decoded[0].data() + 3 * k, *box))) {
            piece.rows.push_back(static_cast<std::uint32_t>(first + k));
        }
    }
    if (piece.rows.size() == n) {  // every row kept: the decoded blocks as they are
        piece.values = std::move(decoded);
        return piece;
    }
    piece.values.resize(r.columns.size());
    for (std::size_t a = 0; a < r.columns.size(); ++a) {
        const auto nc = static_cast<std::size_t>(r.columns[a]->components);
        auto& out = piece.values[a];
        out.reserve(piece.rows.size() * nc);
        for (const auto row : piece.rows) {
            const auto* v = decoded[a].data() + (row - first) * nc;
            out.insert(out.end(), v, v + nc);
        }
    }
    return piece;
}

void Store::read_chosen_rows(const StepRead& r, const std::optional<Box>& box,
                             ParticleStep& p) const {
    const auto index = row_ids(r.info->chunk);
    std::vector<BrickPiece> pieces(r.chosen.size());
    tbb::parallel_for(std::size_t{0}, r.chosen.size(),
                      [&](std::size_t k) { pieces[k] = read_piece(r, r.chosen[k], box); });
    std::size_t total = 0;
    for (const auto& piece : pieces) {
        total += piece.rows.size();
    }
    p.ids.clear();
    p.position.clear();
    p.ids.reserve(total);
    p.position.reserve(3 * total);
    for (std::size_t a = 0; a < p.attributes.size(); ++a) {
        p.attributes[a].clear();
        p.attributes[a].reserve(total * static_cast<std::size_t>(r.columns[a + 1]->components));
    }
    for (auto& piece : pieces) {
        for (const auto row : piece.rows) {
            p.ids.push_back(index->row_ids[row]);
        }
        p.position.insert(p.position.end(), piece.values[0].begin(), piece.values[0].end());
        for (std::size_t a = 0; a < p.attributes.size(); ++a) {
            p.attributes[a].insert(p.attributes[a].end(), piece.values[a + 1].begin(),
                                   piece.values[a + 1].end());
        }
    }
    if (!box && total != r.info->particles) {
        throw FormatError(r.reader->path().string(), std::nullopt, std::nullopt,
                          fmt::format("step {} holds {} particles, the manifest lists {}", r.step,
                                      total, r.info->particles));
    }
}

Trajectories Store::read_trajectories(std::span<const std::uint64_t> ids, std::size_t first,
                                      std::size_t last,
                                      const std::vector<std::string>& attributes) const {
    if (first > last || last >= manifest_.steps.size()) {
        throw ValueError(fmt::format("steps {}:{} are out of range: the store has {} steps", first,
                                     last, manifest_.steps.size()));
    }
    Trajectories t;
    t.ids.assign(ids.begin(), ids.end());
    if (!std::is_sorted(t.ids.begin(), t.ids.end())) {
        std::sort(t.ids.begin(), t.ids.end());
    }
    t.ids.erase(std::unique(t.ids.begin(), t.ids.end()), t.ids.end());
    t.first_step = first;
    t.steps = last - first + 1;
    t.attribute_names = attribute_names(attributes);
    std::vector<const AttributeInfo*> columns = {&manifest_.attributes[0]};
    for (const auto& n : t.attribute_names) {
        columns.push_back(manifest_.attribute(n));
        t.components.push_back(columns.back()->components);
    }
    const auto attribute_index = indices_of(columns, manifest_);
    const std::size_t P = t.ids.size();
    assign_large(t.present, P * t.steps, std::uint8_t{0});
    assign_large(t.position, P * t.steps * 3, 0.0f);
    t.attributes.resize(t.attribute_names.size());
    for (std::size_t a = 0; a < t.attributes.size(); ++a) {
        assign_large(t.attributes[a], P * t.steps * static_cast<std::size_t>(t.components[a]),
                     0.0f);
    }
    const std::size_t B = manifest_.brick_rows;
    tbb::enumerable_thread_specific<std::vector<float>> scratch;  // decoded blocks, reused
    const auto first_chunk = manifest_.steps[first].chunk;
    const auto last_chunk = manifest_.steps[last].chunk;
    for (std::size_t cn = first_chunk; cn <= last_chunk; ++cn) {
        with_context(
            fmt::format("reading trajectories from chunk {} of store '{}'", cn, path_.string()),
            [&] {
                const auto c_reader = chunk(cn);
                const auto& c = *c_reader;
                const auto& ci = manifest_.chunks[cn];
                const std::size_t R = ci.rows;
                std::vector<std::size_t> components;
                for (const auto& a : manifest_.attributes) {
                    components.push_back(static_cast<std::size_t>(a.components));
                }
                if (const auto tracks = find_tracks(c, std::move(components), R, ci.steps)) {
                    // The chunk's tracks: a few kB per wanted particle, read by pread.
                    TrackRequest q;
                    const std::size_t s0 = std::max<std::size_t>(first, ci.first_step);
                    const std::size_t s1 =
                        std::min<std::size_t>(last, ci.first_step + ci.steps - 1);
                    q.first = s0 - ci.first_step;
                    q.count = s1 - s0 + 1;
                    q.out_first = s0 - first;
                    for (const auto* column : columns) {
                        q.attributes.push_back(
                            static_cast<std::size_t>(column - manifest_.attributes.data()));
                    }
                    read_tracks(c, tracks, q, t);
                    return;
                }
                // Rows of the wanted particles, through the fences and the ID blocks they point
                // at: both sorted, so each block is walked once beside the wanted IDs.
                const auto fences =
                    c.read_values<std::uint64_t>(entry(c, {BlockKind::id_fences, 0, 0, ""}, 0));
                std::vector<std::pair<std::size_t, std::uint32_t>> wanted;  // (particle, row)
                std::size_t p = 0;
                while (p < P) {
                    const auto it = std::upper_bound(fences.begin(), fences.end(), t.ids[p]);
                    if (it == fences.begin()) {
                        ++p;
                        continue;
                    }
                    const auto block = static_cast<std::uint32_t>(it - fences.begin() - 1);
                    const auto bids = ValuesOf<std::uint64_t>(
                        c, entry(c, {BlockKind::sorted_ids, 0, block, ""}, 0));
                    const auto brows = ValuesOf<std::uint32_t>(
                        c, entry(c, {BlockKind::sorted_rows, 0, block, ""}, 0));
                    if (bids.size() != brows.size()) {
                        throw FormatError(c.path().string(), std::nullopt, std::nullopt,
                                          fmt::format("ID index block {}: {} IDs but {} rows",
                                                      block, bids.size(), brows.size()));
                    }
                    const std::uint64_t limit =
                        it == fences.end() ? ~std::uint64_t{0} : *it;  // next block's first ID
                    std::size_t i = 0;
                    for (; p < P && t.ids[p] < limit; ++p) {
                        i = bids.lower_bound(i, t.ids[p]);
                        if (i == bids.size() || bids[i] != t.ids[p]) {
                            continue;
                        }
                        const auto row = brows[i];
                        if (row >= R) {
                            throw FormatError(
                                c.path().string(), std::nullopt, std::nullopt,
                                fmt::format("ID {} maps to row {} of {}", t.ids[p], row, R));
                        }
                        wanted.emplace_back(p, row);
                    }
                }
                if (wanted.empty()) {
                    return;
                }
                order_by_row(wanted, R);
                const auto cache = column_cache(cn, c_reader);
                // The bricks that hold them, each with its run of `wanted`.
                std::vector<std::pair<std::size_t, std::size_t>>
                    bricks;  // (brick, first in wanted)
                for (std::size_t k = 0; k < wanted.size(); ++k) {
                    const std::size_t b = wanted[k].second / B;
                    if (bricks.empty() || bricks.back().first != b) {
                        bricks.emplace_back(b, k);
                    }
                }
                const std::size_t s0 = std::max<std::size_t>(first, ci.first_step);
                const std::size_t s1 = std::min<std::size_t>(last, ci.first_step + ci.steps - 1);
                const std::size_t n_steps = s1 - s0 + 1;
                std::vector<std::vector<std::uint8_t>> presence(n_steps);
                for (std::size_t step = s0; step <= s1; ++step) {
                    presence[step - s0] =
                        read_presence(c, static_cast<std::uint32_t>(step - ci.first_step), R);
                }
                for (std::size_t w = 0; w < wanted.size(); ++w) {
                    for (std::size_t step = s0; step <= s1; ++step) {
                        const auto& here = presence[step - s0];
                        if (here.empty() || here[wanted[w].second] != 0) {
                            t.present[t.at(wanted[w].first, step - first)] = 1;
                        }
                    }
                }
                // Brick by brick, all of the chunk's steps of a column at once: each particle's
                // samples of the chunk are then adjacent in the output, written together.
                tbb::parallel_for(std::size_t{0}, bricks.size(), [&](std::size_t k) {
                    const auto [b, begin] = bricks[k];
                    const std::size_t end =
                        k + 1 < bricks.size() ? bricks[k + 1].second : wanted.size();
                    const std::size_t brick_rows = std::min(R, (b + 1) * B) - b * B;
                    std::vector<std::uint32_t> local_rows;  // ascending: wanted is by row
                    local_rows.reserve(end - begin);
                    for (std::size_t w = begin; w < end; ++w) {
                        local_rows.push_back(static_cast<std::uint32_t>(wanted[w].second - b * B));
                    }
                    auto& buffer = scratch.local();
                    for (std::size_t a = 0; a < columns.size(); ++a) {
                        const auto nc = static_cast<std::size_t>(columns[a]->components);
                        const std::size_t per_step = brick_rows * nc;
                        if (buffer.size() < per_step * n_steps) {
                            buffer.resize(per_step * n_steps);
                        }
                        for (std::size_t step = s0; step <= s1; ++step) {
                            // Only the wanted rows (compressed blocks: up to the last one).
                            read_column(
                                *cache, attribute_index[a],
                                static_cast<std::uint32_t>(step - ci.first_step),
                                static_cast<std::uint32_t>(b),
                                std::span<float>(buffer.data() + (step - s0) * per_step, per_step),
                                local_rows);
                        }
                        float* out = a == 0 ? t.position.data() : t.attributes[a - 1].data();
                        for (std::size_t w = begin; w < end; ++w) {
                            const auto [particle, row] = wanted[w];
                            const std::size_t local = row - b * B;
                            float* dst = out + nc * t.at(particle, s0 - first);
                            const float* src = buffer.data() + local * nc;
                            gather_steps(src, per_step, n_steps, nc, dst);
                        }
                    }
                });
                // Rows of absent particles hold filler in the blocks: zeros in the output.
                for (std::size_t step = s0; step <= s1; ++step) {
                    const auto& here = presence[step - s0];
                    if (here.empty()) {
                        continue;
                    }
                    for (const auto& [particle, row] : wanted) {
                        if (here[row] != 0) {
                            continue;
                        }
                        const std::size_t at = t.at(particle, step - first);
                        std::fill_n(t.position.data() + 3 * at, 3, 0.0f);
                        for (std::size_t a = 0; a < t.attributes.size(); ++a) {
                            const auto nc = static_cast<std::size_t>(t.components[a]);
                            std::fill_n(t.attributes[a].data() + nc * at, nc, 0.0f);
                        }
                    }
                }
            });
    }
    return t;
}

std::vector<std::uint64_t> Store::particle_ids(std::size_t first, std::size_t last) const {
    if (first > last || last >= manifest_.steps.size()) {
        throw ValueError(fmt::format("steps {}:{} are out of range: the store has {} steps", first,
                                     last, manifest_.steps.size()));
    }
    std::vector<std::uint64_t> out;
    for (std::size_t cn = manifest_.steps[first].chunk; cn <= manifest_.steps[last].chunk; ++cn) {
        with_context(
            fmt::format("listing the IDs of chunk {} of store '{}'", cn, path_.string()), [&] {
                const auto c_reader = chunk(cn);
                const auto& c = *c_reader;
                // The sorted ID blocks follow each other in ID order: together they
                // are the chunk's IDs, ascending.
                const auto middle = out.size();
                for (std::uint32_t b = 0;; ++b) {
                    const auto* e = c.find({BlockKind::sorted_ids, 0, b, ""});
                    if (e == nullptr) {
                        break;
                    }
                    const auto ids = c.read_values<std::uint64_t>(*e);
                    if (!ids.empty() && out.size() > middle && ids.front() <= out.back()) {
                        throw FormatError(c.path().string(), std::nullopt, e->offset,
                                          fmt::format("sorted ID block {} does not "
                                                      "follow the one before",
                                                      b));
                    }
                    out.insert(out.end(), ids.begin(), ids.end());
                }
                if (out.size() - middle != manifest_.chunks[cn].rows) {
                    throw FormatError(c.path().string(), std::nullopt, std::nullopt,
                                      fmt::format("the ID index holds {} IDs, the "
                                                  "manifest lists {} rows",
                                                  out.size() - middle, manifest_.chunks[cn].rows));
                }
                if (middle > 0) {
                    std::inplace_merge(
                        out.begin(), out.begin() + static_cast<std::ptrdiff_t>(middle), out.end());
                    out.erase(std::unique(out.begin(), out.end()), out.end());
                }
            });
    }
    return out;
}

std::vector<PartStep> Store::read_parts(std::size_t step) const {
    if (step >= manifest_.steps.size()) {
        throw ValueError(fmt::format("step {} is out of range: the store has {} steps", step,
                                     manifest_.steps.size()));
    }
    const auto& info = manifest_.steps[step];
    if (info.topology < 0) {
        return {};
    }
    return with_context(
        fmt::format("reading the parts of step {} of store '{}'", step, path_.string()), [&] {
            const auto& topo = manifest_.topologies[static_cast<std::size_t>(info.topology)];
            const auto tc_reader = chunk(topo.chunk);
            const auto& tc = *tc_reader;
            const auto c_reader = chunk(info.chunk);
            const auto& c = *c_reader;
            std::vector<PartStep> parts;
            for (std::size_t k = 0; k < topo.parts.size(); ++k) {
                const auto& pi = topo.parts[k];
                const auto idx = static_cast<std::uint32_t>(k);
                PartStep p;
                p.number = pi.number;
                p.name = pi.name;
                p.xyz = c.read_values<float>(
                    entry(c, {BlockKind::part_coordinates, info.index, idx, ""}, step));
                if (p.xyz.size() != 3 * pi.nodes) {
                    throw FormatError(c.path().string(), std::nullopt, std::nullopt,
                                      fmt::format("part '{}' has {} nodes at step {}, its "
                                                  "topology {}",
                                                  pi.name, p.xyz.size() / 3, step, pi.nodes));
                }
                for (std::size_t e = 0; e < pi.elements.size(); ++e) {
                    PartElements el;
                    el.type = pi.elements[e].type;
                    el.count = pi.elements[e].count;
                    auto array = [&](const char* name) -> std::vector<std::int32_t> {
                        const auto* be = tc.find({BlockKind::part_elements, topo.index, idx,
                                                  element_block_name(e, el.type, name)});
                        return be ? tc.read_values<std::int32_t>(*be) : std::vector<std::int32_t>{};
                    };
                    el.connectivity = array("connectivity");
                    el.counts = array("counts");
                    el.face_counts = array("face_counts");
                    for (const auto n : el.connectivity) {
                        if (n < 0 || static_cast<std::uint64_t>(n) >= pi.nodes) {
                            throw FormatError(tc.path().string(), std::nullopt, std::nullopt,
                                              fmt::format("part '{}' connectivity names node {} "
                                                          "of {}",
                                                          pi.name, n, pi.nodes));
                        }
                    }
                    p.elements.push_back(std::move(el));
                }
                for (const auto& v : manifest_.part_variables) {
                    const auto* be = c.find({v.per_element ? BlockKind::part_element_values
                                                           : BlockKind::part_node_values,
                                             info.index, idx, v.name});
                    p.values.push_back(be ? c.read_values<float>(*be) : std::vector<float>{});
                }
                parts.push_back(std::move(p));
            }
            return parts;
        });
}

}  // namespace granary::store
