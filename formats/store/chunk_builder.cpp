#include "formats/store/chunk_builder.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/error.h"
#include "formats/store/chunk_file.h"
#include "formats/store/track_frames.h"

namespace granary::store {
namespace {

constexpr std::uint32_t kAbsent = std::numeric_limits<std::uint32_t>::max();

// Spreads the low 21 bits of v so that two zero bits follow each.
std::uint64_t spread_bits(std::uint64_t v) {
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffull;
    v = (v | v << 16) & 0x1f0000ff0000ffull;
    v = (v | v << 8) & 0x100f00f00f00f00full;
    v = (v | v << 4) & 0x10c30c30c30c30c3ull;
    v = (v | v << 2) & 0x1249249249249249ull;
    return v;
}

std::uint64_t morton(const float* p, const std::array<double, 6>& box) {
    std::uint64_t code = 0;
    for (int a = 0; a < 3; ++a) {
        const double extent = box[a + 3] - box[a];
        double t = extent > 0.0 ? (static_cast<double>(p[a]) - box[a]) / extent : 0.0;
        t = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 0.0;
        code |= spread_bits(static_cast<std::uint64_t>(t * 2097151.0)) << a;
    }
    return code;
}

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

// One block waiting to be encoded; encoding runs in parallel, writing in order.
struct Job {
    BlockKey key;
    ValueType type;
    std::uint8_t components;
    std::span<const std::byte> raw;
    Codec codec;
    EncodedBlock encoded;
};

void encode_and_write(std::vector<Job>& jobs, ChunkWriter& writer, int level) {
    tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t i) {
        auto& j = jobs[i];
        j.encoded = encode_block(j.raw, value_size(j.type), j.codec, level, j.components);
    });
    for (auto& j : jobs) {
        writer.add(std::move(j.key), j.type, j.components, j.raw.size(), j.encoded);
    }
    jobs.clear();
}

template <typename T>
std::span<const std::byte> bytes_of(const std::vector<T>& v, std::size_t first = 0,
                                    std::size_t count = std::numeric_limits<std::size_t>::max()) {
    count = std::min(count, v.size() - first);
    return std::as_bytes(std::span<const T>(v.data() + first, count));
}

}  // namespace

std::string element_block_name(std::size_t block, const std::string& type,
                               const std::string& array) {
    return fmt::format("{}/{}/{}", block, type, array);
}

BuiltChunk write_chunk(const std::filesystem::path& file, const ChunkLayout& layout,
                       const std::vector<StepContent>& steps,
                       const std::vector<bool>& topology_here) {
    const std::size_t S = steps.size();
    if (S == 0 || topology_here.size() != S) {
        throw ValueError("a chunk needs at least one step and a topology flag per step");
    }
    for (std::size_t s = 0; s < S; ++s) {
        check_step(steps[s], layout, s);
    }
    const std::size_t B = layout.brick_rows;

    // The chunk's distinct particles, ascending by ID.
    std::vector<std::uint64_t> sorted_ids;
    for (const auto& s : steps) {
        sorted_ids.insert(sorted_ids.end(), s.particles.ids.begin(), s.particles.ids.end());
    }
    tbb::parallel_sort(sorted_ids.begin(), sorted_ids.end());
    sorted_ids.erase(std::unique(sorted_ids.begin(), sorted_ids.end()), sorted_ids.end());
    const std::size_t R = sorted_ids.size();
    if (R >= kAbsent) {
        throw ValueError(fmt::format("{} particles in one chunk is too many", R));
    }

    // Each particle's place in sorted_ids, per step; and its first step and position.
    std::vector<std::vector<std::uint32_t>> slot(S);
    std::vector<std::uint32_t> first_step(R, kAbsent);
    std::vector<const float*> first_position(R, nullptr);
    for (std::size_t s = 0; s < S; ++s) {
        const auto& p = steps[s].particles;
        auto& sl = slot[s];
        sl.resize(p.count());
        tbb::parallel_for(std::size_t{0}, p.count(), [&](std::size_t i) {
            sl[i] = static_cast<std::uint32_t>(
                std::lower_bound(sorted_ids.begin(), sorted_ids.end(), p.ids[i]) -
                sorted_ids.begin());
        });
        std::vector<std::uint8_t> seen(R, 0);
        for (std::size_t i = 0; i < p.count(); ++i) {
            const auto u = sl[i];
            if (seen[u] != 0) {
                throw ValueError(
                    fmt::format("step {} of the chunk (t = {}) lists particle ID {} twice", s,
                                p.time, p.ids[i]));
            }
            seen[u] = 1;
            if (first_step[u] == kAbsent) {
                first_step[u] = static_cast<std::uint32_t>(s);
                first_position[u] = p.position.data() + 3 * i;
            }
        }
    }

    // Rows: by first step, then Morton order of the position there, so bricks are compact.
    std::array<double, 6> box = {
        std::numeric_limits<double>::max(),    std::numeric_limits<double>::max(),
        std::numeric_limits<double>::max(),    std::numeric_limits<double>::lowest(),
        std::numeric_limits<double>::lowest(), std::numeric_limits<double>::lowest()};
    for (std::size_t u = 0; u < R; ++u) {
        for (int a = 0; a < 3; ++a) {
            const double v = first_position[u][a];
            if (std::isfinite(v)) {
                box[a] = std::min(box[a], v);
                box[a + 3] = std::max(box[a + 3], v);
            }
        }
    }
    std::vector<std::uint64_t> code(R);
    tbb::parallel_for(std::size_t{0}, R,
                      [&](std::size_t u) { code[u] = morton(first_position[u], box); });
    std::vector<std::uint32_t> order(R);
    std::iota(order.begin(), order.end(), 0u);
    tbb::parallel_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        return first_step[a] != first_step[b] ? first_step[a] < first_step[b]
               : code[a] != code[b]           ? code[a] < code[b]
                                              : a < b;
    });
    std::vector<std::uint32_t> sorted_rows(R);
    std::vector<std::uint64_t> row_ids(R);
    for (std::size_t r = 0; r < R; ++r) {
        sorted_rows[order[r]] = static_cast<std::uint32_t>(r);
        row_ids[r] = sorted_ids[order[r]];
    }
    code = {};
    order = {};

    ChunkWriter writer(file);
    std::vector<Job> jobs;
    const auto level = layout.zstd_level;
    // The ID index is read with the first step a reader loads from a chunk and by every
    // trajectory lookup. Raw, a lookup is a binary search in the mapped file and the row IDs a
    // copy (LZ4 halves 8-byte IDs but decodes them at about 1 GB/s; zstd slower still); a store
    // asked to be compact (zstd columns) compresses them instead, 20 bytes a row a chunk.
    const bool compact =
        std::any_of(layout.attributes.begin(), layout.attributes.end(),
                    [](const AttributeInfo& a) { return a.codec == Codec::shuffle_zstd; });
    const Codec row_id_codec = compact ? Codec::delta_shuffle_zstd : Codec::raw;
    const Codec sorted_id_codec = compact ? Codec::delta_shuffle_zstd : Codec::raw;
    const Codec sorted_row_codec = compact ? Codec::shuffle_zstd : Codec::raw;
    // The ID index, cut into blocks so that a lookup decodes only the blocks it needs.
    std::vector<std::uint64_t> fences;
    for (std::size_t first = 0, b = 0; first < R; first += B, ++b) {
        fences.push_back(sorted_ids[first]);
        const auto idx = static_cast<std::uint32_t>(b);
        jobs.push_back({{BlockKind::sorted_ids, 0, idx, ""},
                        ValueType::uint64,
                        1,
                        bytes_of(sorted_ids, first, B),
                        sorted_id_codec,
                        {}});
        jobs.push_back({{BlockKind::sorted_rows, 0, idx, ""},
                        ValueType::uint32,
                        1,
                        bytes_of(sorted_rows, first, B),
                        sorted_row_codec,
                        {}});
        // The IDs in row order: a step load takes them as they are instead of inverting the
        // sorted index.
        jobs.push_back({{BlockKind::row_ids, 0, idx, ""},
                        ValueType::uint64,
                        1,
                        bytes_of(row_ids, first, B),
                        row_id_codec,
                        {}});
    }
    jobs.push_back(
        {{BlockKind::id_fences, 0, 0, ""}, ValueType::uint64, 1, bytes_of(fences), Codec::raw, {}});
    encode_and_write(jobs, writer, level);

    BuiltChunk out;
    out.info.rows = R;
    out.info.steps = S;
    out.topology_parts.resize(S);
    if (R > 0) {
        out.id_min = sorted_ids.front();
        out.id_max = sorted_ids.back();
    }
    const std::size_t A = layout.attributes.size();
    out.min.resize(A);
    out.max.resize(A);
    for (std::size_t a = 0; a < A; ++a) {
        const auto nc = static_cast<std::size_t>(layout.attributes[a].components);
        out.min[a].assign(nc, std::numeric_limits<double>::infinity());
        out.max[a].assign(nc, -std::numeric_limits<double>::infinity());
    }
    const std::size_t bricks = (R + B - 1) / B;
    std::vector<std::vector<float>> columns(A);
    std::vector<std::uint8_t> presence;
    std::vector<float> brick_bounds;
    std::vector<std::uint32_t> brick_counts;
    for (std::size_t s = 0; s < S; ++s) {
        const auto& p = steps[s].particles;
        const auto step = static_cast<std::uint32_t>(s);
        presence.assign(R, 0);
        for (std::size_t a = 0; a < A; ++a) {
            const auto nc = static_cast<std::size_t>(layout.attributes[a].components);
            columns[a].assign(R * nc, 0.0f);
            const auto& src = a == 0 ? p.position : p.attributes[a - 1];
            auto& dst = columns[a];
            tbb::parallel_for(std::size_t{0}, p.count(), [&](std::size_t i) {
                const std::size_t r = sorted_rows[slot[s][i]];
                std::copy_n(src.data() + i * nc, nc, dst.data() + r * nc);
            });
            for (std::size_t v = 0; v < src.size(); ++v) {
                const double x = src[v];
                if (!std::isnan(x)) {
                    out.min[a][v % nc] = std::min(out.min[a][v % nc], x);
                    out.max[a][v % nc] = std::max(out.max[a][v % nc], x);
                }
            }
        }
        for (const auto u : slot[s]) {
            presence[sorted_rows[u]] = 1;
        }
        // The spatial index: bounds and count of each brick's present particles.
        brick_bounds.assign(6 * bricks, 0.0f);
        brick_counts.assign(bricks, 0);
        StepInfo info;
        info.index = step;
        info.particles = p.count();
        std::array<double, 6> step_box = box;
        bool any = false;
        tbb::parallel_for(std::size_t{0}, bricks, [&](std::size_t b) {
            float lo[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                           std::numeric_limits<float>::max()};
            float hi[3] = {std::numeric_limits<float>::lowest(),
                           std::numeric_limits<float>::lowest(),
                           std::numeric_limits<float>::lowest()};
            std::uint32_t n = 0;
            for (std::size_t r = b * B; r < std::min(R, (b + 1) * B); ++r) {
                if (presence[r] == 0) {
                    continue;
                }
                ++n;
                for (int a = 0; a < 3; ++a) {
                    const float v = columns[0][3 * r + a];
                    lo[a] = std::min(lo[a], v);
                    hi[a] = std::max(hi[a], v);
                }
            }
            brick_counts[b] = n;
            for (int a = 0; a < 3; ++a) {
                brick_bounds[6 * b + a] = n > 0 ? lo[a] : 0.0f;
                brick_bounds[6 * b + 3 + a] = n > 0 ? hi[a] : 0.0f;
            }
        });
        for (std::size_t b = 0; b < bricks; ++b) {
            if (brick_counts[b] == 0) {
                continue;
            }
            if (!any) {
                for (int a = 0; a < 3; ++a) {
                    step_box[a] = brick_bounds[6 * b + a];
                    step_box[a + 3] = brick_bounds[6 * b + 3 + a];
                }
                any = true;
            }
            for (int a = 0; a < 3; ++a) {
                step_box[a] = std::min<double>(step_box[a], brick_bounds[6 * b + a]);
                step_box[a + 3] = std::max<double>(step_box[a + 3], brick_bounds[6 * b + 3 + a]);
            }
        }
        if (any) {
            info.bounds = step_box;
        }
        out.steps.push_back(info);

        if (p.count() < R) {
            jobs.push_back({{BlockKind::presence, step, 0, ""},
                            ValueType::uint8,
                            1,
                            bytes_of(presence),
                            Codec::shuffle_zstd,
                            {}});
        }
        jobs.push_back({{BlockKind::brick_bounds, step, 0, ""},
                        ValueType::float32,
                        6,
                        bytes_of(brick_bounds),
                        Codec::raw,
                        {}});
        jobs.push_back({{BlockKind::brick_counts, step, 0, ""},
                        ValueType::uint32,
                        1,
                        bytes_of(brick_counts),
                        Codec::shuffle_zstd,
                        {}});
        for (std::size_t a = 0; a < A; ++a) {
            const auto& info_a = layout.attributes[a];
            const auto nc = static_cast<std::size_t>(info_a.components);
            for (std::size_t b = 0; b < bricks; ++b) {
                jobs.push_back(
                    {{BlockKind::column, step, static_cast<std::uint32_t>(b), info_a.name},
                     ValueType::float32,
                     static_cast<std::uint8_t>(nc),
                     bytes_of(columns[a], b * B * nc, B * nc),
                     info_a.codec,
                     {}});
            }
        }
        // Parts: coordinates and variables every step, elements where the topology changes.
        const auto& parts = steps[s].parts;
        for (std::size_t k = 0; k < parts.size(); ++k) {
            const auto& part = parts[k];
            const auto idx = static_cast<std::uint32_t>(k);
            jobs.push_back({{BlockKind::part_coordinates, step, idx, ""},
                            ValueType::float32,
                            3,
                            bytes_of(part.xyz),
                            Codec::shuffle_zstd,
                            {}});
            for (std::size_t v = 0; v < part.values.size() && v < layout.part_variables.size();
                 ++v) {
                if (part.values[v].empty()) {
                    continue;
                }
                const auto& var = layout.part_variables[v];
                jobs.push_back({{var.per_element ? BlockKind::part_element_values
                                                 : BlockKind::part_node_values,
                                 step, idx, var.name},
                                ValueType::float32,
                                static_cast<std::uint8_t>(var.components),
                                bytes_of(part.values[v]),
                                Codec::shuffle_zstd,
                                {}});
            }
            if (!topology_here[s]) {
                continue;
            }
            PartInfo pi;
            pi.number = part.number;
            pi.name = part.name;
            pi.nodes = part.xyz.size() / 3;
            for (const auto& el : part.elements) {
                pi.elements.push_back({el.type, el.count});
            }
            out.topology_parts[s].push_back(std::move(pi));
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
                    jobs.push_back({{BlockKind::part_elements, step, idx,
                                     element_block_name(e, el.type, name)},
                                    ValueType::int32,
                                    1,
                                    bytes_of(*values),
                                    Codec::shuffle_zstd,
                                    {}});
                }
            }
        }
        encode_and_write(jobs, writer, level);
    }
    for (std::size_t a = 0; a < A; ++a) {
        for (std::size_t c = 0; c < out.min[a].size(); ++c) {
            if (out.min[a][c] > out.max[a][c]) {  // no values at all
                out.min[a].clear();
                out.max[a].clear();
                break;
            }
        }
    }
    if (layout.tracks) {
        TrackShape shape;
        shape.steps = S;
        for (const auto& a : layout.attributes) {
            shape.components.push_back(static_cast<std::size_t>(a.components));
        }
        write_tracks(writer, shape, sorted_ids, steps, slot);
    }
    out.info.seal = writer.finish();
    return out;
}

}  // namespace granary::store
