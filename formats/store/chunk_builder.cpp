#include "formats/store/chunk_builder.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "core/error.h"
#include "core/huge_pages.h"
#include "formats/store/block_jobs.h"
#include "formats/store/chunk_file.h"
#include "formats/store/chunk_rows.h"
#include "formats/store/predicted_codec.h"
#include "formats/store/track_frames.h"

namespace granary::store {
namespace {

void check_step(const StepContent& s, const ChunkLayout& layout, std::size_t index) {
    const auto& p = s.particles;
    const std::size_t n = p.count();
    if (p.position.size() != 3 * n) {
        throw ValueError(fmt::format("step {} of the chunk: {} positions for {} particles", index,
                                     p.position.size() / 3, n));
    }
    if (p.attributes.size() + 1 != layout.attributes.size()) {
        throw ValueError(fmt::format("step {} of the chunk: {} attributes, the store has {}", index,
                                     p.attributes.size() + 1, layout.attributes.size()));
    }
    for (std::size_t a = 0; a < p.attributes.size(); ++a) {
        const auto& info = layout.attributes[a + 1];
        if (p.attributes[a].size() != n * static_cast<std::size_t>(info.components)) {
            throw ValueError(fmt::format(
                "step {} of the chunk: attribute '{}' has {} values for {} particles × {}", index,
                info.name, p.attributes[a].size(), n, info.components));
        }
    }
}

std::size_t components_of(const ChunkLayout& layout, std::size_t a) {
    return static_cast<std::size_t>(layout.attributes[a].components);
}

std::size_t total_components(const ChunkLayout& layout) {
    std::size_t n = 0;
    for (std::size_t a = 0; a < layout.attributes.size(); ++a) {
        n += components_of(layout, a);
    }
    return n;
}

// One brick's values at one step: per attribute, the brick's rows × components.
using BrickValues = std::vector<std::span<const float>>;

// What a brick's present particles span: count, bounds and the range of every attribute
// component (NaN left out).
struct BrickStats {
    std::uint32_t count = 0;
    std::vector<float> lo;
    std::vector<float> hi;
};

// The range of component j of `nc` over the rows present (all when `presence` is null): two
// loops, so that the common case of every row present vectorises.
void range_of(const float* v, std::size_t nc, std::size_t j, std::size_t rows,
              const std::uint8_t* presence, float& lo, float& hi) {
    float l = lo;
    float h = hi;
    if (presence == nullptr) {
        for (std::size_t r = 0; r < rows; ++r) {
            const float x = v[r * nc + j];
            l = x < l ? x : l;  // a NaN compares false: left out
            h = x > h ? x : h;
        }
    } else {
        for (std::size_t r = 0; r < rows; ++r) {
            const float x = presence[r] != 0 ? v[r * nc + j] : l;
            l = x < l ? x : l;
            h = presence[r] != 0 && x > h ? x : h;
        }
    }
    lo = l;
    hi = h;
}

BrickStats stats_of(const BrickValues& v, const std::uint8_t* presence, std::size_t rows,
                    const ChunkLayout& layout) {
    BrickStats st;
    const std::size_t C = total_components(layout);
    st.lo.assign(C, std::numeric_limits<float>::infinity());
    st.hi.assign(C, -std::numeric_limits<float>::infinity());
    st.count = presence == nullptr
                   ? static_cast<std::uint32_t>(rows)
                   : static_cast<std::uint32_t>(std::count_if(
                         presence, presence + rows, [](std::uint8_t p) { return p != 0; }));
    std::size_t k = 0;
    for (std::size_t a = 0; a < v.size(); ++a) {
        const std::size_t nc = components_of(layout, a);
        for (std::size_t j = 0; j < nc; ++j, ++k) {
            range_of(v[a].data(), nc, j, rows, presence, st.lo[k], st.hi[k]);
        }
    }
    return st;
}

// A step's spatial index and bounds, brick by brick.
struct StepIndex {
    std::vector<float> bounds;  // per brick: min x y z, max x y z (zeros when empty)
    std::vector<std::uint32_t> counts;
    std::array<double, 6> box{};
    bool any = false;

    void add(const BrickStats& st, std::vector<std::vector<double>>& min,
             std::vector<std::vector<double>>& max) {
        counts.push_back(st.count);
        for (int a = 0; a < 6; ++a) {
            bounds.push_back(st.count > 0 ? (a < 3 ? st.lo[a] : st.hi[a - 3]) : 0.0f);
        }
        if (st.count == 0) {
            return;
        }
        std::size_t k = 0;
        for (std::size_t a = 0; a < min.size(); ++a) {
            for (std::size_t j = 0; j < min[a].size(); ++j, ++k) {
                min[a][j] = std::fmin(min[a][j], st.lo[k]);
                max[a][j] = std::fmax(max[a][j], st.hi[k]);
            }
        }
        for (int a = 0; a < 3; ++a) {
            box[a] = any ? std::min<double>(box[a], st.lo[a]) : st.lo[a];
            box[a + 3] = any ? std::max<double>(box[a + 3], st.hi[a]) : st.hi[a];
        }
        any = true;
    }
};

// What finish() needs of a step: the rows known then, which were present, the bricks already
// written and the values of the rows after them.
struct StepTail {
    double time = 0.0;
    std::size_t rows = 0;
    std::size_t particles = 0;
    std::size_t written_bricks = 0;
    std::vector<std::uint8_t> presence;         // per row known, when some are absent
    std::vector<std::vector<float>> last_rows;  // per attribute: rows after the written bricks
    StepIndex index;                            // of the written bricks
    std::vector<double> quanta;                 // per brick: positions' quantum (lossy stores)
};

// Parts: coordinates and variables every step, elements where the topology changes.
void part_jobs(const StepContent& content, std::uint32_t step, bool topology_here,
               const ChunkLayout& layout, std::vector<PartInfo>& stored,
               std::vector<BlockJob>& jobs) {
    for (std::size_t k = 0; k < content.parts.size(); ++k) {
        const auto& part = content.parts[k];
        const auto idx = static_cast<std::uint32_t>(k);
        jobs.push_back(plain_job({BlockKind::part_coordinates, step, idx, ""}, ValueType::float32,
                                 3, part.xyz, Codec::shuffle_zstd));
        for (std::size_t v = 0; v < part.values.size() && v < layout.part_variables.size(); ++v) {
            if (part.values[v].empty()) {
                continue;
            }
            const auto& var = layout.part_variables[v];
            const auto kind =
                var.per_element ? BlockKind::part_element_values : BlockKind::part_node_values;
            jobs.push_back(plain_job({kind, step, idx, var.name}, ValueType::float32,
                                     static_cast<std::size_t>(var.components), part.values[v],
                                     Codec::shuffle_zstd));
        }
        if (!topology_here) {
            continue;
        }
        PartInfo pi{part.number, part.name, part.xyz.size() / 3, {}};
        for (const auto& el : part.elements) {
            pi.elements.push_back({el.type, el.count});
        }
        stored.push_back(std::move(pi));
        for (std::size_t e = 0; e < part.elements.size(); ++e) {
            const auto& el = part.elements[e];
            const std::pair<const char*, const std::vector<std::int32_t>*> arrays[] = {
                {"connectivity", &el.connectivity},
                {"counts", &el.counts},
                {"face_counts", &el.face_counts}};
            for (const auto& [name, values] : arrays) {
                if (values->empty() && std::string_view(name) != "connectivity") {
                    continue;
                }
                jobs.push_back(plain_job(
                    {BlockKind::part_elements, step, idx, element_block_name(e, el.type, name)},
                    ValueType::int32, 1, *values, Codec::shuffle_zstd));
            }
        }
    }
}

}  // namespace

struct ChunkBuilder::State {
    State(std::filesystem::path file, ChunkLayout l)
        : layout(std::move(l)), writer(std::move(file)) {
        for (std::size_t a = 0; a < layout.attributes.size(); ++a) {
            out.min.emplace_back(components_of(layout, a), std::numeric_limits<double>::infinity());
            out.max.emplace_back(components_of(layout, a),
                                 -std::numeric_limits<double>::infinity());
        }
    }

    ChunkLayout layout;
    ChunkWriter writer;
    ChunkRowMap row_map;
    std::vector<BlockJob> jobs;
    std::vector<std::vector<float>> now;     // per attribute: this step's values by row
    std::vector<std::vector<float>> before;  // the step before's
    std::vector<std::uint8_t> presence;
    std::vector<std::uint32_t> step_rows;   // this step's particles' rows (reused)
    std::deque<std::vector<float>> padded;  // prediction inputs made for the jobs in flight
    std::vector<StepTail> tails;
    BuiltChunk out;
    std::vector<StepContent> kept;  // for tracks only
    std::vector<std::vector<std::uint32_t>> kept_rows;

    [[nodiscard]] std::size_t brick_rows() const { return layout.brick_rows; }
    void scatter(const ParticleStep& p, const std::vector<std::uint32_t>& row_of);
    [[nodiscard]] BrickValues brick(const std::vector<std::vector<float>>& columns, std::size_t b,
                                    std::size_t rows);
    [[nodiscard]] std::optional<Prediction> prediction(std::size_t a, const BrickValues& now_values,
                                                       const BrickValues* before_values,
                                                       double dt) const;
    void column_jobs(std::uint32_t step, std::size_t b, const BrickValues& values,
                     const BrickValues* previous, double dt, double quantum);
    [[nodiscard]] std::vector<double> quantize_positions();
    void finish_step(std::size_t s, std::vector<BrickValues>& previous,
                     std::vector<std::vector<std::vector<float>>>& previous_store);
    void id_index();
};

void ChunkBuilder::State::scatter(const ParticleStep& p, const std::vector<std::uint32_t>& row_of) {
    const std::size_t R = row_map.rows();
    const bool complete = p.count() == R;
    now.resize(layout.attributes.size());
    for (std::size_t a = 0; a < layout.attributes.size(); ++a) {
        const std::size_t nc = components_of(layout, a);
        auto& dst = now[a];
        if (complete) {
            resize_large(dst, R * nc);  // every value is written below
        } else {
            assign_large(dst, R * nc, 0.0f);
        }
        const auto& src = a == 0 ? p.position : p.attributes[a - 1];
        tbb::parallel_for(std::size_t{0}, p.count(), [&](std::size_t i) {
            std::copy_n(src.data() + i * nc, nc, dst.data() + std::size_t{row_of[i]} * nc);
        });
    }
    presence.assign(complete ? 0 : R, 0);
    for (std::size_t i = 0; !complete && i < p.count(); ++i) {
        presence[row_of[i]] = 1;
    }
}

// Brick b's `rows` rows of every attribute; rows the columns do not hold yet (particles that
// appear later in the chunk) are zeros, as the reader sees them.
BrickValues ChunkBuilder::State::brick(const std::vector<std::vector<float>>& columns,
                                       std::size_t b, std::size_t rows) {
    BrickValues v;
    for (std::size_t a = 0; a < columns.size(); ++a) {
        const std::size_t nc = components_of(layout, a);
        const std::size_t first = b * brick_rows() * nc;
        const std::size_t want = rows * nc;
        const std::size_t have = columns[a].size() > first ? columns[a].size() - first : 0;
        if (have >= want) {
            v.emplace_back(columns[a].data() + first, want);
            continue;
        }
        auto& pad = padded.emplace_back(want, 0.0f);
        std::copy_n(columns[a].data() + first, have, pad.begin());
        v.emplace_back(pad);
    }
    return v;
}

std::optional<Prediction> ChunkBuilder::State::prediction(std::size_t a,
                                                          const BrickValues& now_values,
                                                          const BrickValues* before_values,
                                                          double dt) const {
    if (before_values == nullptr || layout.predicted_codec == Codec::raw) {
        return std::nullopt;
    }
    Prediction p;
    p.previous = (*before_values)[a];
    const auto half_dt = static_cast<float>(0.5 * dt);
    if (a == 0 && layout.velocity_attribute && std::isfinite(half_dt) && half_dt > 0.0f) {
        const auto v = *layout.velocity_attribute;
        p.predictor = Predictor::trapezoid;
        p.velocity_before = (*before_values)[v];
        p.velocity_now = now_values[v];
        p.velocity_attribute = static_cast<std::uint16_t>(v);
        p.half_dt = half_dt;
    }
    return p;
}

// --position-precision: each brick's positions rounded to multiples of a quantum that keeps
// them within the precision (predicted_codec.h), before anything is computed from them, so
// that bounds, ranges and the next step's prediction are of what a reader gets back.
std::vector<double> ChunkBuilder::State::quantize_positions() {
    const double precision = layout.attributes[0].precision;
    if (!(precision > 0.0)) {
        return {};
    }
    const std::size_t B = brick_rows();
    const std::size_t R = row_map.rows();
    std::vector<double> quanta((R + B - 1) / B);
    tbb::parallel_for(std::size_t{0}, quanta.size(), [&](std::size_t b) {
        auto values = std::span(now[0]).subspan(3 * b * B, 3 * (std::min(R, (b + 1) * B) - b * B));
        quanta[b] = quantum_for(values, precision);
        quantize(values, quanta[b]);
    });
    return quanta;
}

void ChunkBuilder::State::column_jobs(std::uint32_t step, std::size_t b, const BrickValues& values,
                                      const BrickValues* previous, double dt, double quantum) {
    for (std::size_t a = 0; a < layout.attributes.size(); ++a) {
        const auto& info = layout.attributes[a];
        BlockJob j{{BlockKind::column, step, static_cast<std::uint32_t>(b), info.name},
                   ValueType::float32,
                   static_cast<std::uint8_t>(info.components),
                   std::as_bytes(values[a]),
                   info.codec};
        j.prediction = prediction(a, values, previous, dt);
        j.predicted_codec = layout.predicted_codec;  // also marks a compact store's first step
        j.quantum = a == 0 ? quantum : 0.0;
        jobs.push_back(std::move(j));
    }
}

ChunkBuilder::ChunkBuilder(std::filesystem::path file, ChunkLayout layout)
    : state_(std::make_unique<State>(std::move(file), std::move(layout))) {}
ChunkBuilder::ChunkBuilder(ChunkBuilder&&) noexcept = default;
ChunkBuilder& ChunkBuilder::operator=(ChunkBuilder&&) noexcept = default;
ChunkBuilder::~ChunkBuilder() = default;

std::size_t ChunkBuilder::steps() const {
    return state_->tails.size();
}

void ChunkBuilder::add(const StepContent& content, bool topology_here) {
    auto& st = *state_;
    const std::size_t s = st.tails.size();
    check_step(content, st.layout, s);
    const auto& p = content.particles;
    st.row_map.add_step(p.ids, p.position, p.time, st.step_rows);
    st.scatter(p, st.step_rows);
    const std::size_t R = st.row_map.rows();
    const std::size_t B = st.brick_rows();
    StepTail tail{p.time, R, p.count(), R / B, st.presence, {}, {}, st.quantize_positions()};
    // The bricks filled so far; the last, partly filled one waits for finish().
    std::vector<BrickStats> stats(tail.written_bricks);
    tbb::parallel_for(std::size_t{0}, tail.written_bricks, [&](std::size_t b) {
        const auto values = BrickValues(st.brick(st.now, b, B));
        stats[b] = stats_of(values, st.presence.empty() ? nullptr : st.presence.data() + b * B, B,
                            st.layout);
    });
    for (const auto& b : stats) {
        tail.index.add(b, st.out.min, st.out.max);
    }
    const double dt = s > 0 ? p.time - st.tails.back().time : 0.0;
    for (std::size_t b = 0; b < tail.written_bricks; ++b) {
        const auto values = st.brick(st.now, b, B);
        const auto previous = st.brick(st.before, b, B);
        st.column_jobs(static_cast<std::uint32_t>(s), b, values, s > 0 ? &previous : nullptr, dt,
                       tail.quanta.empty() ? 0.0 : tail.quanta[b]);
    }
    for (std::size_t a = 0; a < st.now.size(); ++a) {
        const std::size_t nc = components_of(st.layout, a);
        tail.last_rows.emplace_back(st.now[a].begin() + tail.written_bricks * B * nc,
                                    st.now[a].end());
    }
    st.out.topology_parts.emplace_back();
    part_jobs(content, static_cast<std::uint32_t>(s), topology_here, st.layout,
              st.out.topology_parts.back(), st.jobs);
    encode_and_write(st.jobs, st.writer, st.layout.zstd_level);
    st.padded.clear();
    std::swap(st.now, st.before);
    st.tails.push_back(std::move(tail));
    if (st.layout.tracks) {
        st.kept.push_back(content);
        st.kept_rows.push_back(st.step_rows);
        // Tracks hold the values the columns hold: the rounded positions of a lossy store.
        const auto& quanta = st.tails.back().quanta;
        auto& xyz = st.kept.back().particles.position;
        for (std::size_t i = 0; !quanta.empty() && i < st.step_rows.size(); ++i) {
            quantize(std::span(xyz).subspan(3 * i, 3), quanta[st.step_rows[i] / B]);
        }
    }
}

// The bricks of step s that add() left: the last, partly filled brick of the rows then known
// and those of rows that appeared later, all sized as the chunk's final rows make them.
void ChunkBuilder::State::finish_step(
    std::size_t s, std::vector<BrickValues>& previous,
    std::vector<std::vector<std::vector<float>>>& previous_store) {
    const auto& tail = tails[s];
    const std::size_t R = row_map.rows();
    const std::size_t B = brick_rows();
    const std::size_t bricks = (R + B - 1) / B;
    StepIndex index = tail.index;
    std::vector<std::vector<std::vector<float>>> store(bricks);
    std::vector<BrickValues> values(bricks);
    std::vector<std::uint8_t> present(B);
    const double dt = s > 0 ? tail.time - tails[s - 1].time : 0.0;
    for (std::size_t b = tail.written_bricks; b < bricks; ++b) {
        const std::size_t n = std::min(B, R - b * B);
        const std::size_t known = tail.rows > b * B ? std::min(n, tail.rows - b * B) : 0;
        for (std::size_t a = 0; a < layout.attributes.size(); ++a) {
            const std::size_t nc = components_of(layout, a);
            auto& v = store[b].emplace_back(n * nc, 0.0f);
            const auto& last = tail.last_rows[a];
            const std::size_t from = (b - tail.written_bricks) * B * nc;
            std::copy_n(last.begin() + static_cast<std::ptrdiff_t>(from), known * nc, v.begin());
            values[b].emplace_back(v);
        }
        for (std::size_t r = 0; r < n; ++r) {
            const std::size_t row = b * B + r;
            present[r] = row < tail.rows && (tail.presence.empty() || tail.presence[row] != 0);
        }
        index.add(stats_of(values[b], present.data(), n, layout), out.min, out.max);
        column_jobs(static_cast<std::uint32_t>(s), b, values[b], s > 0 ? &previous[b] : nullptr, dt,
                    b < tail.quanta.size() ? tail.quanta[b] : 0.0);
    }
    const auto step = static_cast<std::uint32_t>(s);
    std::vector<std::uint8_t> presence_all;
    if (tail.particles < R) {
        presence_all.assign(R, 0);
        for (std::size_t row = 0; row < tail.rows; ++row) {
            presence_all[row] = tail.presence.empty() ? 1 : tail.presence[row];
        }
        jobs.push_back(plain_job({BlockKind::presence, step, 0, ""}, ValueType::uint8, 1,
                                 presence_all, Codec::shuffle_zstd));
    }
    jobs.push_back(plain_job({BlockKind::brick_bounds, step, 0, ""}, ValueType::float32, 6,
                             index.bounds, Codec::raw));
    jobs.push_back(plain_job({BlockKind::brick_counts, step, 0, ""}, ValueType::uint32, 1,
                             index.counts, Codec::shuffle_zstd));
    encode_and_write(jobs, writer, layout.zstd_level);
    StepInfo info;
    info.time = tail.time;
    info.index = step;
    info.particles = tail.particles;
    if (index.any) {
        info.bounds = index.box;
    }
    out.steps.push_back(info);
    previous = std::move(values);
    previous_store = std::move(store);
}

// The ID index, cut into blocks so that a lookup decodes only the blocks it needs. It is read
// with the first step a reader loads from a chunk and by every trajectory lookup: raw, a lookup
// is a binary search in the mapped file and the row IDs a copy; a compact store compresses it
// (20 bytes a row and chunk raw).
void ChunkBuilder::State::id_index() {
    const auto sorted = row_map.sorted();
    const auto& row_ids = row_map.row_ids();
    const bool compact = layout.compact_index;
    const Codec id_codec = compact ? Codec::delta_shuffle_zstd : Codec::raw;
    const Codec row_codec = compact ? Codec::shuffle_zstd : Codec::raw;
    const std::size_t B = brick_rows();
    std::vector<std::uint64_t> fences;
    for (std::size_t first = 0, b = 0; first < row_map.rows(); first += B, ++b) {
        fences.push_back(sorted.ids[first]);
        const auto idx = static_cast<std::uint32_t>(b);
        jobs.push_back({{BlockKind::sorted_ids, 0, idx, ""},
                        ValueType::uint64,
                        1,
                        bytes_of(sorted.ids, first, B),
                        id_codec});
        jobs.push_back({{BlockKind::sorted_rows, 0, idx, ""},
                        ValueType::uint32,
                        1,
                        bytes_of(sorted.rows, first, B),
                        row_codec});
        // The IDs in row order: a step load takes them as they are instead of inverting the
        // sorted index.
        jobs.push_back({{BlockKind::row_ids, 0, idx, ""},
                        ValueType::uint64,
                        1,
                        bytes_of(row_ids, first, B),
                        id_codec});
    }
    jobs.push_back(
        plain_job({BlockKind::id_fences, 0, 0, ""}, ValueType::uint64, 1, fences, Codec::raw));
    encode_and_write(jobs, writer, layout.zstd_level);
    if (!sorted.ids.empty()) {
        out.id_min = sorted.ids.front();
        out.id_max = sorted.ids.back();
    }
    if (layout.tracks) {
        std::vector<std::uint32_t> slot_of_row(row_map.rows());
        for (std::size_t k = 0; k < sorted.rows.size(); ++k) {
            slot_of_row[sorted.rows[k]] = static_cast<std::uint32_t>(k);
        }
        for (auto& r : kept_rows) {
            for (auto& v : r) {
                v = slot_of_row[v];
            }
        }
        TrackShape shape;
        shape.steps = kept.size();
        for (std::size_t a = 0; a < layout.attributes.size(); ++a) {
            shape.components.push_back(components_of(layout, a));
        }
        write_tracks(writer, shape, sorted.ids, kept, kept_rows);
    }
}

BuiltChunk ChunkBuilder::finish() {
    auto& st = *state_;
    if (st.tails.empty()) {
        throw ValueError("a chunk needs at least one step");
    }
    st.id_index();
    std::vector<BrickValues> previous;
    std::vector<std::vector<std::vector<float>>> previous_store;
    for (std::size_t s = 0; s < st.tails.size(); ++s) {
        st.finish_step(s, previous, previous_store);
    }
    for (std::size_t a = 0; a < st.out.min.size(); ++a) {
        if (!st.out.min[a].empty() && st.out.min[a][0] > st.out.max[a][0]) {  // no values
            st.out.min[a].clear();
            st.out.max[a].clear();
        }
    }
    st.out.info.rows = st.row_map.rows();
    st.out.info.steps = st.tails.size();
    st.out.info.seal = st.writer.finish();
    return std::move(st.out);
}

std::string element_block_name(std::size_t block, const std::string& type,
                               const std::string& array) {
    return fmt::format("{}/{}/{}", block, type, array);
}

}  // namespace granary::store
