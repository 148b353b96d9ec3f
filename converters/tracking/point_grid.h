#pragma once
// Points sorted into cubic cells, for the particle tracker's searches (internal to
// converters/tracking). Cells are runs in key order, not hashed, so that queries made in cell
// order read them nearly in sequence.

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>
#include <limits>
#include <span>
#include <tuple>
#include <utility>
#include <vector>

namespace granary::tracking::grid {

using Vec = glm::dvec3;   // arithmetic
using Point = glm::vec3;  // storage, at the files' own precision
using Index = std::uint32_t;
using Keyed = std::vector<std::pair<std::uint64_t, Index>>;
constexpr Index kNone = std::numeric_limits<Index>::max();
/// Loops over particles run in tasks of this many.
constexpr std::size_t kGrain = 4096;

/// The `i`-th of the 3-vectors interleaved in `values`.
inline Vec vec_at(std::span<const float> values, std::size_t i) {
    return {values[3 * i], values[3 * i + 1], values[3 * i + 2]};
}

template <typename Body>
void parallel_range(std::size_t n, Body&& body) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain),
                      [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
}

/// A point found near a query: its squared distance and its place in the grid's sorted order.
struct Near {
    double distance2;
    Index sorted;
};

/// Points sorted into cubic cells: finds every point within half a cell side of a query by
/// visiting the 2×2×2 cells nearest to it. Cells are runs in key order, not hashed, so that
/// queries made in cell order read them nearly in sequence.
class PointGrid {
  public:
    /// Where one task's last searches found their cell columns: the next ones start there.
    struct Cursor {
        std::array<std::size_t, 9> hint{};
        std::array<std::size_t, 81> ring{};  // nearest(): columns within 4 cells
    };

    /// Sorts `points` into cells of side `cell`, reusing the storage of the last build.
    void build(const std::vector<Point>& points, double cell) {
        inverse_cell_ = 1.0 / cell;
        sort_by_cell(points, keyed_);
        order_.resize(keyed_.size());
        sorted_.resize(keyed_.size());
        parallel_range(keyed_.size(), [&](std::size_t begin, std::size_t end) {
            for (std::size_t k = begin; k != end; ++k) {
                order_[k] = keyed_[k].second;
                sorted_[k] = points[keyed_[k].second];
            }
        });
        run_key_.clear();
        run_begin_.clear();
        for (std::size_t k = 0; k < keyed_.size(); ++k) {
            if (k == 0 || keyed_[k].first != keyed_[k - 1].first) {
                run_key_.push_back(keyed_[k].first);
                run_begin_.push_back(static_cast<Index>(k));
            }
        }
        run_begin_.push_back(static_cast<Index>(keyed_.size()));
        find_occupied_box();
    }

    /// (cell, index) of each of `points` into `keyed`, sorted: each cell's points together, in
    /// the same order whatever the thread count.
    void sort_by_cell(const std::vector<Point>& points, Keyed& keyed) const {
        keyed.resize(points.size());
        parallel_range(points.size(), [&](std::size_t begin, std::size_t end) {
            for (std::size_t i = begin; i != end; ++i) {
                const auto c = cell_of(points[i]);
                keyed[i] = {key(c[0], c[1], c[2]), static_cast<Index>(i)};
            }
        });
        tbb::parallel_sort(keyed.begin(), keyed.end());
    }

    /// The point at place `s` of the sorted order.
    [[nodiscard]] const Point& point(Index s) const { return sorted_[s]; }

    /// For each point in sorted order, its index in the points given to build().
    [[nodiscard]] const std::vector<Index>& order() const { return order_; }

    /// Calls visit(k, point) for every point within half a cell of `p` (and some farther);
    /// k is the point's place in sorted order.
    template <typename Visit>
    void visit_near(const Vec& p, Cursor& cursor, Visit&& visit) const {
        for_each_run(p, cursor, [&](Index begin, Index end) {
            for (Index k = begin; k != end; ++k) {
                visit(k, sorted_[k]);
            }
        });
    }

    /// How many points visit_near(p) would visit.
    [[nodiscard]] std::size_t count_near(const Vec& p, Cursor& cursor) const {
        std::size_t count = 0;
        for_each_run(p, cursor, [&](Index begin, Index end) { count += end - begin; });
        return count;
    }

    /// The `k` points nearest to `p` within `limit` that `accept(sorted)` takes, nearest first,
    /// into `out`: shells of cells around p's cell are searched outwards until the k-th found
    /// lies closer than any point not yet searched could.
    template <typename Accept>
    void nearest(const Vec& p, double limit, std::size_t k, Cursor& cursor, Accept&& accept,
                 std::vector<Near>& out) const {
        out.clear();
        if (k == 0 || run_key_.empty()) {
            return;
        }
        const auto c = cell_of(p);
        const double cell = 1.0 / inverse_cell_;
        const double limit2 = limit * limit;
        for (std::int64_t h = 0;; ++h) {
            visit_shell(c, h, cursor, [&](Index begin, Index end) {
                for (Index s = begin; s != end; ++s) {
                    const Vec d = Vec(sorted_[s]) - p;
                    const double d2 = glm::dot(d, d);
                    if (d2 <= limit2 && (out.size() < k || d2 < out.back().distance2) &&
                        accept(s)) {
                        insert_nearest(out, k, {d2, s});
                    }
                }
            });
            // Every point outside the searched box lies at least this far from p.
            double complete = std::numeric_limits<double>::infinity();
            for (int a = 0; a < 3; ++a) {
                const double frac = p[a] * inverse_cell_ - static_cast<double>(c[a]);
                const double near = std::min(frac, 1.0 - frac);
                complete =
                    std::min(complete, (std::max(near, 0.0) + static_cast<double>(h)) * cell);
            }
            const bool full = out.size() == k && out.back().distance2 <= complete * complete;
            if (full || complete >= limit || covers_occupied(c, h)) {
                return;
            }
        }
    }

  private:
    /// The smallest box of cells that holds every point.
    void find_occupied_box() {
        low_.fill(kHalfRange);
        high_.fill(-kHalfRange);
        for (const auto k : run_key_) {
            const std::array<std::int64_t, 3> c{
                static_cast<std::int64_t>(k >> 42) - kHalfRange,
                static_cast<std::int64_t>((k >> 21) & ((1U << 21) - 1)) - kHalfRange,
                static_cast<std::int64_t>(k & ((1U << 21) - 1)) - kHalfRange};
            for (int a = 0; a < 3; ++a) {
                low_[a] = std::min(low_[a], c[a]);
                high_[a] = std::max(high_[a], c[a]);
            }
        }
    }

    [[nodiscard]] bool covers_occupied(const std::array<std::int64_t, 3>& c, std::int64_t h) const {
        for (int a = 0; a < 3; ++a) {
            if (c[a] - h > low_[a] || c[a] + h < high_[a]) {
                return false;
            }
        }
        return true;
    }

    static void insert_nearest(std::vector<Near>& out, std::size_t k, Near found) {
        auto at = std::upper_bound(out.begin(), out.end(), found, [](const Near& a, const Near& b) {
            return std::tie(a.distance2, a.sorted) < std::tie(b.distance2, b.sorted);
        });
        out.insert(at, found);
        if (out.size() > k) {
            out.pop_back();
        }
    }

    /// Calls f(begin, end) for the points of the cells whose largest offset from `c` along any
    /// axis is exactly h (the cell itself for h = 0).
    template <typename F>
    void visit_shell(const std::array<std::int64_t, 3>& c, std::int64_t h, Cursor& cursor,
                     F&& f) const {
        const auto column = [&](std::int64_t x, std::int64_t y, std::int64_t z0, std::int64_t z1) {
            if (x < -kHalfRange || x >= kHalfRange || y < -kHalfRange || y >= kHalfRange) {
                return;
            }
            z0 = std::max(z0, -kHalfRange);
            z1 = std::min(z1, kHalfRange - 1);
            const auto dx = x - c[0];
            const auto dy = y - c[1];
            std::size_t fallback = 0;
            auto& hint = std::abs(dx) <= 4 && std::abs(dy) <= 4
                             ? cursor.ring[static_cast<std::size_t>(9 * (dx + 4) + dy + 4)]
                             : fallback;
            const std::uint64_t first = key(x, y, z0);
            const std::uint64_t last = key(x, y, z1);
            for (std::size_t r = seek(hint, first); r < run_key_.size() && run_key_[r] <= last;
                 ++r) {
                f(run_begin_[r], run_begin_[r + 1]);
            }
        };
        for (std::int64_t x = c[0] - h; x <= c[0] + h; ++x) {
            for (std::int64_t y = c[1] - h; y <= c[1] + h; ++y) {
                if (std::abs(x - c[0]) == h || std::abs(y - c[1]) == h) {
                    column(x, y, c[2] - h, c[2] + h);
                } else {
                    column(x, y, c[2] - h, c[2] - h);
                    column(x, y, c[2] + h, c[2] + h);
                }
            }
        }
    }

    // 21 bits per axis. Far-out points are clamped onto the outermost cells, which keeps the
    // search exact (neighbouring cells stay neighbours) and only makes those cells fuller.
    static constexpr std::int64_t kHalfRange = std::int64_t{1} << 20;

    /// Calls f(begin, end) for the points of each of the 2×2×2 cells nearest to `p`.
    template <typename F>
    void for_each_run(const Vec& p, Cursor& cursor, F&& f) const {
        const auto c = cell_of(p);
        // The ball of radius cell/2 about p lies in the cell pair, per axis, nearer to p.
        std::array<std::int64_t, 3> low{};
        for (int a = 0; a < 3; ++a) {
            const double frac = p[a] * inverse_cell_ - static_cast<double>(c[a]);
            low[a] = frac < 0.5 ? c[a] - 1 : c[a];
        }
        for (std::int64_t x = low[0]; x <= low[0] + 1; ++x) {
            for (std::int64_t y = low[1]; y <= low[1] + 1; ++y) {
                auto& hint =
                    cursor.hint[static_cast<std::size_t>(3 * (x - c[0] + 1) + y - c[1] + 1)];
                // Cells (x, y, z) and (x, y, z + 1) have consecutive keys.
                const std::uint64_t first = key(x, y, low[2]);
                for (std::size_t r = seek(hint, first);
                     r < run_key_.size() && run_key_[r] <= first + 1; ++r) {
                    f(run_begin_[r], run_begin_[r + 1]);
                }
            }
        }
    }

    template <typename P>
    [[nodiscard]] std::array<std::int64_t, 3> cell_of(const P& p) const {
        std::array<std::int64_t, 3> c{};
        for (int a = 0; a < 3; ++a) {
            const double scaled = std::floor(static_cast<double>(p[a]) * inverse_cell_);
            c[a] = static_cast<std::int64_t>(std::clamp(
                scaled, static_cast<double>(-kHalfRange + 1), static_cast<double>(kHalfRange - 2)));
        }
        return c;
    }
    static std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
        return (static_cast<std::uint64_t>(x + kHalfRange) << 42) |
               (static_cast<std::uint64_t>(y + kHalfRange) << 21) |
               static_cast<std::uint64_t>(z + kHalfRange);
    }

    /// The first run whose key is ≥ `k`, galloping from `hint` (which it moves there): searches
    /// in cell order find it in a few steps, others in O(log n).
    std::size_t seek(std::size_t& hint, std::uint64_t k) const {
        const std::size_t n = run_key_.size();
        const std::size_t h = std::min(hint, n);
        std::size_t from = 0;  // the answer lies in [from, to]
        std::size_t to = n;
        std::size_t step = 1;
        if (h < n && run_key_[h] < k) {
            from = h + 1;
            while (from + step - 1 < n && run_key_[from + step - 1] < k) {
                from += step;
                step *= 2;
            }
            to = std::min(from + step - 1, n);
        } else {
            to = h;
            while (to >= step && run_key_[to - step] >= k) {
                to -= step;
                step *= 2;
            }
            from = to >= step ? to - step + 1 : 0;
        }
        const auto base = run_key_.begin();
        hint =
            static_cast<std::size_t>(std::lower_bound(base + static_cast<std::ptrdiff_t>(from),
                                                      base + static_cast<std::ptrdiff_t>(to), k) -
                                     base);
        return hint;
    }

    double inverse_cell_ = 1.0;
    std::array<std::int64_t, 3> low_{};  // the occupied cells' box
    std::array<std::int64_t, 3> high_{};
    Keyed keyed_;
    std::vector<Index> order_;
    std::vector<Point> sorted_;           // the points in sorted order
    std::vector<std::uint64_t> run_key_;  // one per non-empty cell, ascending
    std::vector<Index> run_begin_;        // where each cell's points start, plus the end
};

}  // namespace granary::tracking::grid
