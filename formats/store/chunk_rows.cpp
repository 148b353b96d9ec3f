#include "formats/store/chunk_rows.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <numeric>

#include "core/error.h"
#include "core/huge_pages.h"
#include "core/morton_order.h"

namespace granary::store {
namespace {

// A table over the ID range costs 4 bytes per possible ID: worth it while the range is within a
// few times the particles (solvers number them nearly densely), and far cheaper than hashing.
constexpr std::uint64_t kDenseRangePerRow = 4;
constexpr std::uint64_t kDenseRangeFloor = 1u << 16;

using MinMax = std::pair<std::uint64_t, std::uint64_t>;

MinMax id_bounds(std::span<const std::uint64_t> ids) {
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, ids.size(), 1 << 14),
        MinMax{std::numeric_limits<std::uint64_t>::max(), 0},
        [&](const tbb::blocked_range<std::size_t>& b, MinMax m) {
            for (std::size_t i = b.begin(); i != b.end(); ++i) {
                m.first = std::min(m.first, ids[i]);
                m.second = std::max(m.second, ids[i]);
            }
            return m;
        },
        [](MinMax a, MinMax b) {
            return MinMax{std::min(a.first, b.first), std::max(a.second, b.second)};
        });
}

// The particles `which` (indices into the step) in the Morton order of their positions there.
void morton_order_of(std::vector<std::uint32_t>& which, std::span<const float> xyz) {
    std::vector<float> points(3 * which.size());
    tbb::parallel_for(std::size_t{0}, which.size(), [&](std::size_t k) {
        std::copy_n(xyz.data() + 3 * std::size_t{which[k]}, 3, points.data() + 3 * k);
    });
    const auto order = morton_order(points, 3);
    std::vector<std::uint32_t> sorted(which.size());
    for (std::size_t k = 0; k < order.size(); ++k) {
        sorted[k] = which[order[k]];
    }
    which = std::move(sorted);
}

[[noreturn]] void duplicate(std::size_t step, double time, std::uint64_t id) {
    throw ValueError(
        fmt::format("step {} of the chunk (t = {}) lists particle ID {} twice", step, time, id));
}

}  // namespace

std::uint32_t ChunkRowMap::find(std::uint64_t id) const {
    if (dense_) {
        return id >= base_ && id - base_ < table_.size() ? table_[id - base_] : kNoRow;
    }
    const auto it = sparse_.find(id);
    return it == sparse_.end() ? kNoRow : it->second;
}

void ChunkRowMap::reserve_range(std::span<const std::uint64_t> ids) {
    if (!dense_ || ids.empty()) {
        return;
    }
    auto [lo, hi] = id_bounds(ids);
    if (!table_.empty()) {
        lo = std::min(lo, base_);
        hi = std::max(hi, base_ + table_.size() - 1);
    }
    const std::uint64_t span = hi - lo;
    const std::uint64_t limit =
        std::max<std::uint64_t>(kDenseRangePerRow * (rows() + ids.size()), kDenseRangeFloor);
    if (span < limit && span < kNoRow) {
        if (lo != base_ || span + 1 != table_.size()) {
            std::vector<std::uint32_t> wider;
            assign_large(wider, span + 1, kNoRow);
            std::copy(table_.begin(), table_.end(), wider.begin() + (base_ - lo));
            table_ = std::move(wider);
            base_ = lo;
        }
        return;
    }
    for (std::size_t v = 0; v < table_.size(); ++v) {
        if (table_[v] != kNoRow) {
            sparse_.emplace(base_ + v, table_[v]);
        }
    }
    table_ = {};
    dense_ = false;
}

void ChunkRowMap::add_rows(std::span<const std::uint64_t> ids, std::span<const float> xyz,
                           std::vector<std::uint32_t>& rows, double time) {
    std::vector<std::uint32_t> fresh;
    for (std::size_t i = 0; i < ids.size(); ++i) {
        if (rows[i] == kNoRow) {
            fresh.push_back(static_cast<std::uint32_t>(i));
        }
    }
    if (row_ids_.size() + fresh.size() >= kNoRow) {
        throw ValueError(
            fmt::format("{} particles in one chunk is too many", row_ids_.size() + fresh.size()));
    }
    morton_order_of(fresh, xyz);
    row_ids_.reserve(row_ids_.size() + fresh.size());
    claim_.reserve(claim_.size() + fresh.size());
    for (const auto i : fresh) {
        if (find(ids[i]) != kNoRow) {  // given a row a moment ago: listed twice in this step
            duplicate(steps_ - 1, time, ids[i]);
        }
        const auto row = static_cast<std::uint32_t>(row_ids_.size());
        if (dense_) {
            table_[ids[i] - base_] = row;
        } else {
            sparse_.emplace(ids[i], row);
        }
        row_ids_.push_back(ids[i]);
        claim_.push_back(i);
        rows[i] = row;
    }
}

void ChunkRowMap::add_step(std::span<const std::uint64_t> ids, std::span<const float> xyz,
                           double time, std::vector<std::uint32_t>& rows) {
    ++steps_;
    reserve_range(ids);
    resize_large(rows, ids.size());
    // Each particle claims its row, then checks that the claim held: a row claimed twice is an
    // ID listed twice. Plain stores and loads, where an atomic exchange per particle (a locked
    // instruction on a cache line missed at random) cost a fifth of a conversion.
    tbb::parallel_for(std::size_t{0}, ids.size(), [&](std::size_t i) {
        const auto row = find(ids[i]);
        rows[i] = row;
        if (row != kNoRow) {
            std::atomic_ref<std::uint32_t>(claim_[row])
                .store(static_cast<std::uint32_t>(i), std::memory_order_relaxed);
        }
    });
    std::atomic<std::size_t> twice{std::numeric_limits<std::size_t>::max()};
    tbb::parallel_for(std::size_t{0}, ids.size(), [&](std::size_t i) {
        if (rows[i] != kNoRow && claim_[rows[i]] != i) {
            twice.store(i, std::memory_order_relaxed);
        }
    });
    if (const auto i = twice.load(); i != std::numeric_limits<std::size_t>::max()) {
        duplicate(steps_ - 1, time, ids[i]);
    }
    add_rows(ids, xyz, rows, time);
}

SortedIds ChunkRowMap::sorted() const {
    SortedIds out;
    out.ids.reserve(rows());
    out.rows.reserve(rows());
    if (dense_) {
        for (std::size_t v = 0; v < table_.size(); ++v) {
            if (table_[v] != kNoRow) {
                out.ids.push_back(base_ + v);
                out.rows.push_back(table_[v]);
            }
        }
        return out;
    }
    std::vector<std::uint32_t> order(rows());
    std::iota(order.begin(), order.end(), 0u);
    tbb::parallel_sort(order.begin(), order.end(),
                       [&](std::uint32_t a, std::uint32_t b) { return row_ids_[a] < row_ids_[b]; });
    for (const auto r : order) {
        out.ids.push_back(row_ids_[r]);
        out.rows.push_back(r);
    }
    return out;
}

}  // namespace granary::store
