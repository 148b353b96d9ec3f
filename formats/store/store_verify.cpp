#include "formats/store/store_verify.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <memory>
#include <set>

#include "core/error.h"
#include "formats/store/brick_columns.h"
#include "formats/store/chunk_builder.h"
#include "formats/store/chunk_file.h"
#include "formats/store/track_frames.h"

namespace granary::store {
namespace {

bool chunk_wide(BlockKind kind) {
    return kind == BlockKind::sorted_ids || kind == BlockKind::sorted_rows ||
           kind == BlockKind::id_fences || kind == BlockKind::row_ids ||
           kind == BlockKind::track_fences || kind == BlockKind::tracks;
}

std::string block_name(const BlockKey& key) {
    switch (key.kind) {
        case BlockKind::column:
            return fmt::format("column '{}' brick {}", key.name, key.index);
        case BlockKind::sorted_ids:
        case BlockKind::sorted_rows:
        case BlockKind::row_ids:
            return fmt::format("{} block {}", block_kind_name(key.kind), key.index);
        case BlockKind::part_coordinates:
            return fmt::format("part coordinates of part {}", key.index);
        case BlockKind::part_node_values:
        case BlockKind::part_element_values:
        case BlockKind::part_elements:
            return fmt::format("{} '{}' of part {}", block_kind_name(key.kind), key.name,
                               key.index);
        case BlockKind::id_fences:
        case BlockKind::track_fences:
        case BlockKind::tracks:
        case BlockKind::presence:
        case BlockKind::brick_bounds:
        case BlockKind::brick_counts:
            break;
    }
    return std::string(block_kind_name(key.kind));
}

// An error message without the leading "<path>, " or "<path>: " that the problem's file says.
std::string without_path(const std::string& message, const std::filesystem::path& path) {
    const auto p = path.string();
    if (message.size() > p.size() + 2 && message.compare(0, p.size(), p) == 0 &&
        (message[p.size()] == ',' || message[p.size()] == ':') && message[p.size() + 1] == ' ') {
        return message.substr(p.size() + 2);
    }
    return message;
}

template <typename T>
std::vector<T> as_values(const std::vector<std::byte>& bytes) {
    std::vector<T> v(bytes.size() / sizeof(T));
    std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
    return v;
}

// Verifies one chunk; problems go to `report`.
class ChunkCheck {
  public:
    ChunkCheck(const Store& store, std::size_t number, const std::vector<std::size_t>& steps,
               VerifyReport& out, const std::function<void(VerifyProblem)>& report)
        : store_(store),
          m_(store.manifest()),
          info_(m_.chunks[number]),
          number_(number),
          steps_(steps),
          out_(out),
          report_(report) {}

    // Returns the steps of the chunk found intact.
    std::vector<std::size_t> run() {
        const auto path = store_.path() / info_.file;
        try {
            reader_ = std::make_unique<ChunkReader>(path, info_.seal);
        } catch (const Error& e) {
            problem(std::nullopt, "",
                    fmt::format("{}{}", without_path(e.what(), path), steps_text()));
            return {};
        }
        read_every_block();
        check_directory_totals();
        try {
            // Rows and bricks come from the manifest, which has no checksum: they are held to
            // the chunk's ID index before anything is sized by them.
            if (rows_match_index()) {
                check_ids();
                check_tracks();
                check_topologies();
                for (const auto step : steps_) {
                    check_step(step);
                }
            }
        } catch (const Error& e) {
            problem(std::nullopt, "", without_path(e.what(), reader_->path()));
        }
        std::vector<std::size_t> intact;
        if (chunk_damaged_) {
            return intact;
        }
        for (const auto step : steps_) {
            if (damaged_.count(step) == 0) {
                intact.push_back(step);
            }
        }
        return intact;
    }

  private:
    std::string steps_text() const {
        if (steps_.empty()) {
            return "";
        }
        return steps_.size() == 1
                   ? fmt::format(" (step {} cannot be read)", steps_.front())
                   : fmt::format(" (steps {} to {} cannot be read)", steps_.front(), steps_.back());
    }

    void problem(std::optional<std::size_t> step, std::string block, std::string reason) {
        if (step) {
            damaged_.insert(*step);
        } else {
            chunk_damaged_ = true;
        }
        report_({info_.file, step, std::move(block), std::move(reason)});
    }

    // The store step of a per-step block, or nullopt (chunk-wide, or a step the chunk lacks).
    std::optional<std::size_t> step_of(const BlockKey& key) const {
        if (chunk_wide(key.kind) || key.step >= steps_.size()) {
            return std::nullopt;
        }
        return steps_[key.step];
    }

    void read_every_block() {
        const auto& entries = reader_->entries();
        std::vector<std::string> failure(entries.size());
        tbb::parallel_for(std::size_t{0}, entries.size(), [&](std::size_t i) {
            const auto& e = entries[i];
            if (e.raw_size > info_.seal.raw_bytes) {
                failure[i] = fmt::format(
                    "decodes to {} bytes, more than the {} the manifest lists "
                    "for the whole chunk",
                    e.raw_size, info_.seal.raw_bytes);
                return;
            }
            if (is_predicted(e.codec)) {
                return;  // decoded with the step before it, below
            }
            try {
                std::vector<std::byte> buffer(e.raw_size);
                reader_->read(e, buffer);
            } catch (const Error& err) {
                failure[i] = failure_text(err);
            }
        });
        decode_predicted_chains(failure);
        for (std::size_t i = 0; i < entries.size(); ++i) {
            const auto& e = entries[i];
            ++out_.blocks_checked;
            if (!failure[i].empty()) {
                failed_.insert(e.key);
                problem(step_of(e.key), block_name(e.key), failure[i]);
                continue;
            }
            out_.bytes_checked += e.stored_size;
            if (!chunk_wide(e.key.kind) && e.key.step >= steps_.size()) {
                problem(std::nullopt, block_name(e.key),
                        fmt::format("a block for step {} of a chunk the manifest lists with {} "
                                    "steps",
                                    e.key.step, steps_.size()));
            }
        }
    }

    std::string failure_text(const Error& err) const {
        auto text = without_path(err.what(), reader_->path());
        return text.empty() ? "cannot be read" : text;
    }

    // Predicted column blocks decode only from the same brick's step before: each brick's
    // columns are decoded from the chunk's first step on. A block that fails stops its chain;
    // the blocks after it are reported as undecodable.
    void decode_predicted_chains(std::vector<std::string>& failure) {
        const auto& entries = reader_->entries();
        if (!has_predicted_blocks(*reader_)) {
            return;
        }
        std::map<BlockKey, std::size_t> index;
        std::set<std::uint32_t> bricks;
        for (std::size_t i = 0; i < entries.size(); ++i) {
            if (entries[i].key.kind == BlockKind::column) {
                index[entries[i].key] = i;
                bricks.insert(entries[i].key.index);
            }
        }
        const std::vector<std::uint32_t> list(bricks.begin(), bricks.end());
        tbb::parallel_for(std::size_t{0}, list.size(),
                          [&](std::size_t k) { decode_brick_chain(list[k], index, failure); });
    }

    void decode_brick_chain(std::uint32_t brick, const std::map<BlockKey, std::size_t>& index,
                            std::vector<std::string>& failure) {
        const auto first = index.find({BlockKind::column, 0, brick, m_.attributes[0].name});
        if (first == index.end()) {
            return;  // reported as missing by the step checks
        }
        const std::size_t rows = reader_->entries()[first->second].raw_size / 12;
        BrickColumns columns(*reader_, m_.attributes, brick, rows);
        for (std::size_t a = 0; a < m_.attributes.size(); ++a) {
            std::string broken;
            for (std::uint32_t s = 0; s < steps_.size(); ++s) {
                const auto at = index.find({BlockKind::column, s, brick, m_.attributes[a].name});
                if (at == index.end()) {
                    break;
                }
                if (!broken.empty()) {
                    failure[at->second] = broken;
                    continue;
                }
                try {
                    (void)columns.at(a, s);
                } catch (const Error& err) {
                    failure[at->second] = failure_text(err);
                    broken = fmt::format(
                        "cannot be decoded: it is predicted from step {}'s "
                        "block, which cannot",
                        s);
                }
            }
        }
    }

    void check_directory_totals() {
        std::uint64_t raw = 0;
        for (const auto& e : reader_->entries()) {
            raw += e.raw_size;
        }
        if (raw != info_.seal.raw_bytes) {
            problem(std::nullopt, "",
                    fmt::format("the blocks decode to {} bytes, the manifest lists {}", raw,
                                info_.seal.raw_bytes));
        }
    }

    // The entry for `key` if it is there, intact and of `type` with `values` values (of
    // `components` components); else reports what is wrong and returns nullptr.
    const BlockEntry* expect(std::optional<std::size_t> step, const BlockKey& key, ValueType type,
                             std::uint64_t values, std::optional<int> components = std::nullopt) {
        const auto* e = reader_->find(key);
        if (e == nullptr) {
            problem(step, block_name(key), "missing: the chunk's directory does not list it");
            return nullptr;
        }
        if (failed_.count(key) != 0) {
            return nullptr;  // reported when it was read
        }
        if (e->type != type || (components && e->components != *components)) {
            problem(step, block_name(key),
                    fmt::format("holds {} x {}, expected {} x {}", value_type_name(e->type),
                                e->components, value_type_name(type),
                                components ? *components : e->components));
            return nullptr;
        }
        if (e->raw_size != values * value_size(type)) {
            problem(step, block_name(key),
                    fmt::format("holds {} values, expected {}", e->values(), values));
            return nullptr;
        }
        return e;
    }

    template <typename T>
    std::vector<T> values_of(const BlockEntry& e) {
        std::vector<std::byte> bytes(e.raw_size);
        reader_->read(e, bytes);
        return as_values<T>(bytes);
    }

    std::size_t bricks() const {
        const std::size_t B = m_.brick_rows;
        return static_cast<std::size_t>((info_.rows + B - 1) / B);
    }

    std::size_t brick_size(std::size_t b) const {
        const std::size_t B = m_.brick_rows;
        return std::min<std::size_t>(B, static_cast<std::size_t>(info_.rows) - b * B);
    }

    bool rows_match_index() {
        std::uint64_t indexed = 0;
        for (const auto& e : reader_->entries()) {
            if (e.key.kind == BlockKind::sorted_ids) {
                indexed += e.values();
            }
        }
        if (indexed != info_.rows) {
            problem(std::nullopt, "sorted ids",
                    fmt::format("the ID index holds {} particles, the manifest lists {} rows{}",
                                indexed, info_.rows, steps_text()));
            return false;
        }
        return true;
    }

    void check_ids() {
        const std::size_t nb = bricks();
        const auto* fences_entry =
            expect(std::nullopt, {BlockKind::id_fences, 0, 0, ""}, ValueType::uint64, nb);
        std::vector<std::uint64_t> fences;
        if (fences_entry != nullptr) {
            fences = values_of<std::uint64_t>(*fences_entry);
        }
        std::vector<std::uint8_t> row_seen(static_cast<std::size_t>(info_.rows), 0);
        // The IDs in row order, which must agree with the sorted index row for row.
        std::vector<std::uint64_t> row_ids(static_cast<std::size_t>(info_.rows), 0);
        std::vector<std::uint8_t> row_id_known(static_cast<std::size_t>(info_.rows), 0);
        for (std::size_t b = 0; b < nb; ++b) {
            const auto idx = static_cast<std::uint32_t>(b);
            const auto n = brick_size(b);
            if (const auto* e =
                    expect(std::nullopt, {BlockKind::row_ids, 0, idx, ""}, ValueType::uint64, n)) {
                const auto ids = values_of<std::uint64_t>(*e);
                if (ids.size() == n) {
                    std::copy(ids.begin(), ids.end(),
                              row_ids.begin() + static_cast<std::ptrdiff_t>(b * m_.brick_rows));
                    std::fill_n(
                        row_id_known.begin() + static_cast<std::ptrdiff_t>(b * m_.brick_rows), n,
                        std::uint8_t{1});
                }
            }
        }
        bool complete = true;
        std::optional<std::uint64_t> previous;
        for (std::size_t b = 0; b < nb; ++b) {
            const auto idx = static_cast<std::uint32_t>(b);
            const auto n = brick_size(b);
            const auto* ids_entry =
                expect(std::nullopt, {BlockKind::sorted_ids, 0, idx, ""}, ValueType::uint64, n);
            const auto* rows_entry =
                expect(std::nullopt, {BlockKind::sorted_rows, 0, idx, ""}, ValueType::uint32, n);
            if (ids_entry == nullptr || rows_entry == nullptr) {
                complete = false;
                continue;
            }
            const auto ids = values_of<std::uint64_t>(*ids_entry);
            const auto rows = values_of<std::uint32_t>(*rows_entry);
            const auto name = block_name({BlockKind::sorted_ids, 0, idx, ""});
            if (!fences.empty() && !ids.empty() && fences[b] != ids.front()) {
                problem(std::nullopt, "id fences",
                        fmt::format("fence {} is ID {}, its block starts with ID {}", b, fences[b],
                                    ids.front()));
            }
            for (std::size_t i = 0; i < ids.size(); ++i) {
                if (previous && ids[i] <= *previous) {
                    problem(std::nullopt, name,
                            fmt::format("IDs not ascending: {} after {}", ids[i], *previous));
                    break;
                }
                if (ids[i] < m_.ids.min || ids[i] > m_.ids.max) {
                    problem(std::nullopt, name,
                            fmt::format("ID {} is outside the manifest's ID range {} to {}", ids[i],
                                        m_.ids.min, m_.ids.max));
                    break;
                }
                previous = ids[i];
            }
            for (std::size_t i = 0; i < rows.size() && i < ids.size(); ++i) {
                const auto r = rows[i];
                if (r < row_ids.size() && row_id_known[r] != 0 && row_ids[r] != ids[i]) {
                    problem(std::nullopt, block_name({BlockKind::row_ids, 0, idx, ""}),
                            fmt::format("row {} holds ID {}, the sorted index says {}", r,
                                        row_ids[r], ids[i]));
                    break;
                }
            }
            for (const auto r : rows) {
                if (r >= row_seen.size() || row_seen[r] != 0) {
                    problem(std::nullopt, block_name({BlockKind::sorted_rows, 0, idx, ""}),
                            r >= row_seen.size()
                                ? fmt::format("names row {} of {}", r, row_seen.size())
                                : fmt::format("names row {} twice", r));
                    break;
                }
                row_seen[r] = 1;
            }
        }
        if (complete &&
            std::find(row_seen.begin(), row_seen.end(), std::uint8_t{0}) != row_seen.end()) {
            problem(std::nullopt, "sorted rows", "the ID index does not name every row");
        }
    }

    // Tracks: present when the manifest says so, every frame intact, its IDs ascending
    // through the chunk and at its fence. (That they equal the columns is the writer's; the
    // round-trip tests compare every value.)
    void check_tracks() {
        std::vector<std::size_t> components;
        for (const auto& a : m_.attributes) {
            components.push_back(static_cast<std::size_t>(a.components));
        }
        TrackBlocks blocks;
        try {
            blocks = find_tracks(*reader_, components, static_cast<std::size_t>(info_.rows),
                                 steps_.size());
        } catch (const Error& e) {
            problem(std::nullopt, "tracks", without_path(e.what(), reader_->path()));
            return;
        }
        if (!blocks) {
            if (m_.tracks) {
                problem(std::nullopt, "tracks",
                        "missing: the manifest says the store's chunks have tracks");
            }
            return;
        }
        if (failed_.count(blocks.fences->key) != 0 || failed_.count(blocks.tracks->key) != 0) {
            return;  // reported when it was read
        }
        const auto fences = values_of<std::uint64_t>(*blocks.fences);
        TrackFrame frame;
        std::optional<std::uint64_t> previous;
        std::size_t particles = 0;
        for (std::size_t f = 0; f < fences.size(); ++f) {
            try {
                read_frame(*reader_, blocks, fences, f, frame);
            } catch (const Error& e) {
                problem(std::nullopt, "tracks", without_path(e.what(), reader_->path()));
                return;
            }
            for (std::size_t j = 0; j < frame.particles; ++j, ++particles) {
                const auto id = frame.id(j);
                if ((previous && id <= *previous) || id < m_.ids.min || id > m_.ids.max) {
                    problem(std::nullopt, "tracks",
                            fmt::format("frame {} holds ID {} after {} (the manifest's IDs are {} "
                                        "to {})",
                                        f, id, previous.value_or(0), m_.ids.min, m_.ids.max));
                    return;
                }
                previous = id;
            }
        }
        if (particles != info_.rows) {
            problem(
                std::nullopt, "tracks",
                fmt::format("the frames hold {} particles, the chunk {}", particles, info_.rows));
        }
    }

    void check_topologies() {
        for (const auto& t : m_.topologies) {
            if (t.chunk != number_ || t.index >= steps_.size()) {
                continue;
            }
            const auto step = steps_[t.index];
            for (std::size_t k = 0; k < t.parts.size(); ++k) {
                const auto& p = t.parts[k];
                for (std::size_t e = 0; e < p.elements.size(); ++e) {
                    const BlockKey key{BlockKind::part_elements, t.index,
                                       static_cast<std::uint32_t>(k),
                                       element_block_name(e, p.elements[e].type, "connectivity")};
                    if (reader_->find(key) == nullptr) {
                        problem(step, block_name(key),
                                "missing: the chunk's directory does not list it");
                    }
                }
            }
        }
    }

    void check_step(std::size_t step) {
        const auto& s = m_.steps[step];
        const auto si = s.index;
        const std::size_t R = static_cast<std::size_t>(info_.rows);
        const std::size_t nb = bricks();
        const auto* counts_entry =
            expect(step, {BlockKind::brick_counts, si, 0, ""}, ValueType::uint32, nb);
        (void)expect(step, {BlockKind::brick_bounds, si, 0, ""}, ValueType::float32, 6 * nb, 6);
        std::vector<std::uint32_t> counts;
        if (counts_entry != nullptr) {
            counts = values_of<std::uint32_t>(*counts_entry);
            std::uint64_t total = 0;
            for (const auto c : counts) {
                total += c;
            }
            if (total != s.particles) {
                problem(step, "brick counts",
                        fmt::format("the bricks hold {} particles, the manifest lists {}", total,
                                    s.particles));
            }
        }
        const BlockKey presence_key{BlockKind::presence, si, 0, ""};
        if (s.particles < R || reader_->find(presence_key) != nullptr) {
            if (const auto* e = expect(step, presence_key, ValueType::uint8, R)) {
                const auto present = values_of<std::uint8_t>(*e);
                std::uint64_t total = 0;
                for (std::size_t b = 0; b < nb; ++b) {
                    std::uint32_t here = 0;
                    for (std::size_t r = b * m_.brick_rows; r < b * m_.brick_rows + brick_size(b);
                         ++r) {
                        here += present[r] != 0 ? 1u : 0u;
                    }
                    total += here;
                    if (!counts.empty() && counts[b] != here) {
                        problem(step, "presence",
                                fmt::format("brick {} has {} rows present, its count is {}", b,
                                            here, counts[b]));
                        break;
                    }
                }
                if (total != s.particles) {
                    problem(step, "presence",
                            fmt::format("{} rows present, the manifest lists {} particles", total,
                                        s.particles));
                }
            }
        } else if (!counts.empty()) {
            for (std::size_t b = 0; b < nb; ++b) {
                if (counts[b] != brick_size(b)) {
                    problem(step, "brick counts",
                            fmt::format("brick {} counts {} of its {} rows, and no presence block "
                                        "says which",
                                        b, counts[b], brick_size(b)));
                    break;
                }
            }
        }
        for (const auto& a : m_.attributes) {
            for (std::size_t b = 0; b < nb; ++b) {
                (void)expect(step, {BlockKind::column, si, static_cast<std::uint32_t>(b), a.name},
                             a.type, brick_size(b) * static_cast<std::size_t>(a.components),
                             a.components);
            }
        }
        if (s.topology >= 0) {
            const auto& t = m_.topologies[static_cast<std::size_t>(s.topology)];
            for (std::size_t k = 0; k < t.parts.size(); ++k) {
                (void)expect(step,
                             {BlockKind::part_coordinates, si, static_cast<std::uint32_t>(k), ""},
                             ValueType::float32, 3 * t.parts[k].nodes, 3);
            }
        }
    }

    const Store& store_;
    const Manifest& m_;
    const ChunkInfo& info_;
    std::size_t number_;
    const std::vector<std::size_t>& steps_;
    VerifyReport& out_;
    const std::function<void(VerifyProblem)>& report_;
    std::unique_ptr<ChunkReader> reader_;
    std::set<BlockKey> failed_;
    std::set<std::size_t> damaged_;
    bool chunk_damaged_ = false;
};

}  // namespace

std::string describe(const VerifyProblem& p) {
    std::string line = p.file;
    if (p.step) {
        line += fmt::format(": step {}", *p.step);
    }
    if (!p.block.empty()) {
        line += ": " + p.block;
    }
    return line + ": " + p.reason;
}

VerifyReport verify_store(const Store& store, const VerifyProgress& progress,
                          std::size_t max_problems) {
    const auto& m = store.manifest();
    VerifyReport out;
    out.chunks = m.chunks.size();
    out.steps = m.steps.size();
    const std::function<void(VerifyProblem)> report = [&](VerifyProblem p) {
        ++out.problems_found;
        if (out.problems.size() < max_problems) {
            out.problems.push_back(std::move(p));
        }
    };
    // The steps of each chunk, from the steps' own entries (the manifest parser has checked
    // that they place every step in its chunk).
    std::vector<std::vector<std::size_t>> steps_of(m.chunks.size());
    for (std::size_t i = 0; i < m.steps.size(); ++i) {
        steps_of.at(m.steps[i].chunk).push_back(i);
    }
    for (std::size_t c = 0; c < m.chunks.size(); ++c) {
        ChunkCheck check(store, c, steps_of[c], out, report);
        for (const auto step : check.run()) {
            try {
                const auto p = store.read_step(step, {"position"});
                if (p.ids.size() != m.steps[step].particles ||
                    p.position.size() != 3 * p.ids.size()) {
                    report({m.chunks[c].file, step, "",
                            fmt::format("reads back {} particles with {} coordinates, the "
                                        "manifest lists {}",
                                        p.ids.size(), p.position.size(), m.steps[step].particles)});
                    continue;
                }
                ++out.steps_intact;
            } catch (const Error& e) {
                report({m.chunks[c].file, step, "",
                        fmt::format("does not read back: {}",
                                    without_path(e.what(), store.path() / m.chunks[c].file))});
            }
        }
        if (progress) {
            progress(c + 1, m.chunks.size());
        }
    }
    return out;
}

}  // namespace granary::store
