#pragma once
// Dijkstra over reduced costs along alternating paths of a linking (internal to
// converters/tracking): the search both solve_assignment and link_regrets run.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

#include "converters/tracking/sparse_assignment.h"

namespace granary::tracking {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Dijkstra over columns: the real ones are [0, columns), row r's fallback is columns + r.
class PathSearch {
  public:
    PathSearch(const SparseCosts& costs, std::size_t columns, double unlinked)
        : costs_(costs), columns_(columns), unlinked_(unlinked) {
        const std::size_t n = columns + costs.rows();
        distance_.assign(n, kInfinity);
        via_row_.assign(n, kUnlinked);
        settled_.assign(n, 0);
    }

    /// The cheapest end of an alternating path from `start`, not using the link `start` →
    /// `banned`: end_cost(col, d) is what ending at `col`, reached at reduced distance d,
    /// would cost (infinity where `col` is no end; never below d). Searches no farther than
    /// `limit`: (column, cost), or (kUnlinked, limit).
    template <typename EndCost>
    std::pair<std::uint32_t, double> run(const Assignment& a, std::uint32_t start,
                                         std::uint32_t banned, double limit, EndCost&& end_cost) {
        clear();
        if (++stamp_ == 0) {  // wrapped: forget every old stamp
            std::fill(settled_.begin(), settled_.end(), 0);
            stamp_ = 1;
        }
        relax_row(a, start, 0.0, banned);
        std::pair<std::uint32_t, double> best{kUnlinked, limit};
        while (!heap_.empty()) {
            const auto [d, col] = heap_.top();
            heap_.pop();
            if (settled_[col] == stamp_ || d > distance_[col]) {
                continue;
            }
            if (d >= best.second) {
                break;
            }
            if (const double cost = end_cost(col, d); cost < kInfinity) {
                if (cost < best.second) {
                    best = {col, cost};
                }
                continue;  // an end: no path goes on through it
            }
            settled_[col] = stamp_;
            scanned_.push_back(col);
            relax_row(a, owner(a, col), d, kUnlinked);
        }
        return best;
    }

    [[nodiscard]] const std::vector<std::uint32_t>& scanned() const { return scanned_; }
    [[nodiscard]] double distance(std::uint32_t col) const { return distance_[col]; }
    [[nodiscard]] std::uint32_t via_row(std::uint32_t col) const { return via_row_[col]; }

    /// The row that holds column `col` (a fallback is held by its own row or by none).
    [[nodiscard]] std::uint32_t owner(const Assignment& a, std::uint32_t col) const {
        if (col < columns_) {
            return a.row_of_column[col];
        }
        const auto r = static_cast<std::uint32_t>(col - columns_);
        return a.column_of_row[r] == kUnlinked ? r : kUnlinked;
    }

  private:
    void relax(std::uint32_t col, std::uint32_t row, double d) {
        // A settled column keeps its path even where rounding makes a reduced cost a hair
        // below 0: rewiring it could close a cycle in the paths.
        if (d < distance_[col] && settled_[col] != stamp_) {
            if (distance_[col] == kInfinity) {
                touched_.push_back(col);
            }
            distance_[col] = d;
            via_row_[col] = row;
            heap_.emplace(d, col);
        }
    }

    void relax_row(const Assignment& a, std::uint32_t row, double d, std::uint32_t banned) {
        const double u = a.row_price[row];
        for (auto e = costs_.row_begin[row]; e != costs_.row_begin[row + 1]; ++e) {
            const auto col = costs_.column[e];
            if (col != banned) {
                relax(col, row, d + costs_.cost[e] - u - a.column_price[col]);
            }
        }
        relax(static_cast<std::uint32_t>(columns_ + row), row,
              d + unlinked_ - u - a.fallback_price[row]);
    }

    void clear() {
        for (const auto col : touched_) {
            distance_[col] = kInfinity;
            via_row_[col] = kUnlinked;
        }
        touched_.clear();
        scanned_.clear();
        heap_ = {};
    }

    using Entry = std::pair<double, std::uint32_t>;
    const SparseCosts& costs_;
    std::size_t columns_;
    double unlinked_;
    std::vector<double> distance_;
    std::vector<std::uint32_t> via_row_;
    std::vector<std::uint32_t> settled_;
    std::uint32_t stamp_ = 0;
    std::vector<std::uint32_t> touched_;
    std::vector<std::uint32_t> scanned_;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap_;
};

}  // namespace granary::tracking
