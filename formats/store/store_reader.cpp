#include "formats/store/store_reader.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include "core/error.h"
#include "formats/store/chunk_builder.h"

namespace granary::store {

struct Store::ChunkIndex {
    std::vector<std::uint64_t> row_ids;  ///< the ID of every row of the chunk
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
      last_index_(std::move(o.last_index_)) {}

Store& Store::operator=(Store&& o) noexcept {
    path_ = std::move(o.path_);
    manifest_ = std::move(o.manifest_);
    chunks_ = std::move(o.chunks_);
    last_index_ = std::move(o.last_index_);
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
        if (e.key.kind == BlockKind::sorted_ids) {
            listed += e.values();
            ++id_blocks;
        }
    }
    if (listed != rows || id_blocks != blocks) {
        throw FormatError(c.path().string(), std::nullopt, std::nullopt,
                          fmt::format("the chunk's ID index holds {} IDs in {} blocks, the "
                                      "manifest lists {} rows",
                                      listed, id_blocks, rows));
    }
    auto index = std::make_shared<ChunkIndex>();
    index->row_ids.resize(rows);
    tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t b) {
        const auto idx = static_cast<std::uint32_t>(b);
        const auto ids =
            c.read_values<std::uint64_t>(entry(c, {BlockKind::sorted_ids, 0, idx, ""}, 0));
        const auto rws =
            c.read_values<std::uint32_t>(entry(c, {BlockKind::sorted_rows, 0, idx, ""}, 0));
        if (ids.size() != rws.size()) {
            throw FormatError(
                c.path().string(), std::nullopt, std::nullopt,
                fmt::format("ID index block {}: {} IDs but {} rows", b, ids.size(), rws.size()));
        }
        for (std::size_t i = 0; i < ids.size(); ++i) {
            if (rws[i] >= rows) {
                throw FormatError(
                    c.path().string(), std::nullopt, std::nullopt,
                    fmt::format("ID index block {} names row {} of {}", b, rws[i], rows));
            }
            index->row_ids[rws[i]] = ids[i];
        }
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
            const auto c_reader = chunk(info.chunk);
            const auto& c = *c_reader;
            const std::size_t R = manifest_.chunks[info.chunk].rows;
            const std::size_t B = manifest_.brick_rows;
            const std::size_t bricks = (R + B - 1) / B;
            const auto si = info.index;
            const auto presence = read_presence(c, si, R);
            const auto counts =
                c.read_values<std::uint32_t>(entry(c, {BlockKind::brick_counts, si, 0, ""}, step));
            std::vector<float> bounds;
            if (box) {
                bounds = c.read_values<float>(entry(c, {BlockKind::brick_bounds, si, 0, ""}, step));
            }
            if (counts.size() != bricks || (box && bounds.size() != 6 * bricks)) {
                throw FormatError(c.path().string(), std::nullopt, std::nullopt,
                                  fmt::format("step {}: the spatial index does not match {} bricks",
                                              step, bricks));
            }
            std::vector<std::size_t> chosen;
            for (std::size_t b = 0; b < bricks; ++b) {
                if (counts[b] > 0 && (!box || meets(bounds.data() + 6 * b, *box))) {
                    chosen.push_back(b);
                }
            }
            // Columns: position first, then the chosen attributes.
            std::vector<const AttributeInfo*> columns = {&manifest_.attributes[0]};
            for (const auto& n : names) {
                columns.push_back(manifest_.attribute(n));
            }
            const auto index = row_ids(info.chunk);
            if (!box && presence.empty()) {
                // Every row present and wanted: each block decodes straight into the output.
                p.time = info.time;
                p.ids.assign(index->row_ids.begin(), index->row_ids.end());
                p.position.resize(3 * R);
                p.attributes.resize(names.size());
                for (std::size_t a = 0; a < names.size(); ++a) {
                    p.attributes[a].resize(R *
                                           static_cast<std::size_t>(columns[a + 1]->components));
                }
                tbb::parallel_for(std::size_t{0}, bricks * columns.size(), [&](std::size_t job) {
                    const std::size_t b = job / columns.size();
                    const std::size_t a = job % columns.size();
                    const auto nc = static_cast<std::size_t>(columns[a]->components);
                    const std::size_t first = b * B * nc;
                    const std::size_t n = (std::min(R, (b + 1) * B) - b * B) * nc;
                    auto& out = a == 0 ? p.position : p.attributes[a - 1];
                    const auto& e = entry(
                        c, {BlockKind::column, si, static_cast<std::uint32_t>(b), columns[a]->name},
                        step);
                    if (e.raw_size != n * sizeof(float)) {
                        throw FormatError(
                            c.path().string(), std::nullopt, e.offset,
                            fmt::format("column '{}' brick {}: {} bytes, expected {}",
                                        columns[a]->name, b, e.raw_size, n * sizeof(float)));
                    }
                    c.read(e, std::as_writable_bytes(std::span<float>(out.data() + first, n)));
                });
                if (R != info.particles) {
                    throw FormatError(
                        c.path().string(), std::nullopt, std::nullopt,
                        fmt::format("step {} holds {} particles, the manifest lists {}", step, R,
                                    info.particles));
                }
                return;
            }
            // Per chosen brick: the rows kept (present, inside the box) and their values.
            struct Piece {
                std::vector<std::uint32_t> rows;
                std::vector<std::vector<float>> values;
            };
            std::vector<Piece> pieces(chosen.size());
            tbb::parallel_for(std::size_t{0}, chosen.size(), [&](std::size_t k) {
                const std::size_t b = chosen[k];
                const std::size_t first = b * B;
                const std::size_t n = std::min(R, first + B) - first;
                auto& piece = pieces[k];
                std::vector<std::vector<float>> decoded(columns.size());
                for (std::size_t a = 0; a < columns.size(); ++a) {
                    const auto& e = entry(
                        c, {BlockKind::column, si, static_cast<std::uint32_t>(b), columns[a]->name},
                        step);
                    const auto nc = static_cast<std::size_t>(columns[a]->components);
                    if (e.raw_size != n * nc * sizeof(float)) {
                        throw FormatError(
                            c.path().string(), std::nullopt, e.offset,
                            fmt::format("column '{}' brick {}: {} bytes, expected {}",
                                        columns[a]->name, b, e.raw_size, n * nc * sizeof(float)));
                    }
                    decoded[a] = c.read_values<float>(e);
                }
                for (std::size_t r = 0; r < n; ++r) {
                    if ((presence.empty() || presence[first + r] != 0) &&
                        (!box || inside(decoded[0].data() + 3 * r, *box))) {
                        piece.rows.push_back(static_cast<std::uint32_t>(first + r));
                    }
                }
                if (piece.rows.size() == n) {  // every row kept: the decoded blocks as they are
                    piece.values = std::move(decoded);
                    return;
                }
                piece.values.resize(columns.size());
                for (std::size_t a = 0; a < columns.size(); ++a) {
                    const auto nc = static_cast<std::size_t>(columns[a]->components);
                    auto& out = piece.values[a];
                    out.reserve(piece.rows.size() * nc);
                    for (const auto r : piece.rows) {
                        const auto* v = decoded[a].data() + (r - first) * nc;
                        out.insert(out.end(), v, v + nc);
                    }
                }
            });
            p.time = info.time;
            std::size_t total = 0;
            for (const auto& piece : pieces) {
                total += piece.rows.size();
            }
            p.ids.clear();
            p.position.clear();
            p.ids.reserve(total);
            p.position.reserve(3 * total);
            p.attributes.resize(names.size());
            for (std::size_t a = 0; a < names.size(); ++a) {
                p.attributes[a].clear();
                p.attributes[a].reserve(total *
                                        static_cast<std::size_t>(columns[a + 1]->components));
            }
            for (auto& piece : pieces) {
                for (const auto r : piece.rows) {
                    p.ids.push_back(index->row_ids[r]);
                }
                p.position.insert(p.position.end(), piece.values[0].begin(), piece.values[0].end());
                for (std::size_t a = 0; a < names.size(); ++a) {
                    p.attributes[a].insert(p.attributes[a].end(), piece.values[a + 1].begin(),
                                           piece.values[a + 1].end());
                }
            }
            if (!box && total != info.particles) {
                throw FormatError(c.path().string(), std::nullopt, std::nullopt,
                                  fmt::format("step {} holds {} particles, the manifest lists {}",
                                              step, total, info.particles));
            }
        });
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
    std::sort(t.ids.begin(), t.ids.end());
    t.ids.erase(std::unique(t.ids.begin(), t.ids.end()), t.ids.end());
    t.first_step = first;
    t.steps = last - first + 1;
    t.attribute_names = attribute_names(attributes);
    std::vector<const AttributeInfo*> columns = {&manifest_.attributes[0]};
    for (const auto& n : t.attribute_names) {
        columns.push_back(manifest_.attribute(n));
        t.components.push_back(columns.back()->components);
    }
    const std::size_t P = t.ids.size();
    t.present.assign(P * t.steps, 0);
    t.position.assign(P * t.steps * 3, 0.0f);
    t.attributes.resize(t.attribute_names.size());
    for (std::size_t a = 0; a < t.attributes.size(); ++a) {
        t.attributes[a].assign(P * t.steps * static_cast<std::size_t>(t.components[a]), 0.0f);
    }
    const std::size_t B = manifest_.brick_rows;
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
                // Rows of the wanted particles, through the fences and the ID blocks they point at.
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
                    const auto bids = c.read_values<std::uint64_t>(
                        entry(c, {BlockKind::sorted_ids, 0, block, ""}, 0));
                    const auto brows = c.read_values<std::uint32_t>(
                        entry(c, {BlockKind::sorted_rows, 0, block, ""}, 0));
                    const std::uint64_t limit =
                        it == fences.end() ? ~std::uint64_t{0} : *it;  // next block's first ID
                    for (; p < P && t.ids[p] < limit; ++p) {
                        const auto at = std::lower_bound(bids.begin(), bids.end(), t.ids[p]);
                        if (at != bids.end() && *at == t.ids[p]) {
                            const auto row = brows.at(static_cast<std::size_t>(at - bids.begin()));
                            if (row >= R) {
                                throw FormatError(
                                    c.path().string(), std::nullopt, std::nullopt,
                                    fmt::format("ID {} maps to row {} of {}", t.ids[p], row, R));
                            }
                            wanted.emplace_back(p, row);
                        }
                    }
                }
                if (wanted.empty()) {
                    return;
                }
                std::sort(wanted.begin(), wanted.end(),
                          [](const auto& a, const auto& b) { return a.second < b.second; });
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
                for (std::size_t step = s0; step <= s1; ++step) {
                    const auto si = static_cast<std::uint32_t>(step - ci.first_step);
                    const std::size_t ts = step - first;
                    const auto presence = read_presence(c, si, R);
                    tbb::parallel_for(std::size_t{0}, bricks.size(), [&](std::size_t k) {
                        const auto [b, begin] = bricks[k];
                        const std::size_t end =
                            k + 1 < bricks.size() ? bricks[k + 1].second : wanted.size();
                        for (std::size_t a = 0; a < columns.size(); ++a) {
                            const auto nc = static_cast<std::size_t>(columns[a]->components);
                            const auto& e = entry(c,
                                                  {BlockKind::column, si,
                                                   static_cast<std::uint32_t>(b), columns[a]->name},
                                                  step);
                            const auto values = c.read_values<float>(e);
                            for (std::size_t w = begin; w < end; ++w) {
                                const auto [particle, row] = wanted[w];
                                const std::size_t local = row - b * B;
                                if ((local + 1) * nc > values.size()) {
                                    throw FormatError(c.path().string(), std::nullopt, e.offset,
                                                      fmt::format("column '{}' brick {} is short",
                                                                  columns[a]->name, b));
                                }
                                const bool here = presence.empty() || presence[row] != 0;
                                if (!here) {
                                    continue;
                                }
                                const std::size_t at = t.at(particle, ts);
                                t.present[at] = 1;
                                auto* dst = a == 0 ? t.position.data() + 3 * at
                                                   : t.attributes[a - 1].data() + nc * at;
                                std::copy_n(values.data() + local * nc, nc, dst);
                            }
                        }
                    });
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
        const auto index = row_ids(cn);
        const auto middle = out.size();
        out.insert(out.end(), index->row_ids.begin(), index->row_ids.end());
        std::sort(out.begin() + static_cast<std::ptrdiff_t>(middle), out.end());
        std::inplace_merge(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(middle),
                           out.end());
        out.erase(std::unique(out.begin(), out.end()), out.end());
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
