#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <functional>
#include <queue>
#include <utility>
#include <vector>

#include "converters/tracking/path_search.h"
#include "converters/tracking/sparse_assignment.h"

// Forbidding a link (r, c) frees row r and column c. The best linking without it then differs
// by a cycle from r back to c, or by a path from r to a free column (the column it ends on is
// taken) together with a path into c from a row that leaves its own column free (or none). The
// forward search finds the first two from r; a backward search from c prices the third.

namespace granary::tracking {
namespace {

/// The candidates by column: which rows may take each column, at what cost.
struct ByColumn {
    std::vector<std::uint32_t> begin;
    std::vector<std::uint32_t> row;
    std::vector<double> cost;

    ByColumn(const SparseCosts& costs, std::size_t columns) : begin(columns + 1, 0) {
        for (const auto col : costs.column) {
            ++begin[col + 1];
        }
        for (std::size_t k = 0; k < columns; ++k) {
            begin[k + 1] += begin[k];
        }
        row.resize(costs.column.size());
        cost.resize(costs.column.size());
        auto fill = begin;
        for (std::uint32_t r = 0; r < costs.rows(); ++r) {
            for (auto e = costs.row_begin[r]; e != costs.row_begin[r + 1]; ++e) {
                const auto at = fill[costs.column[e]]++;
                row[at] = r;
                cost[at] = costs.cost[e];
            }
        }
    }
};

/// The cheapest change that puts a freed column c to use (or leaves it free, giving up its
/// price): rows move into c, each freeing the column it held, the last one freed giving up
/// its price. Dijkstra backwards over columns; every term is ≥ 0.
class IntoColumnSearch {
  public:
    IntoColumnSearch(const ByColumn& by_column, std::size_t columns)
        : by_column_(by_column), distance_(columns, kInfinity) {}

    double run(const Assignment& a, std::uint32_t freed, double limit) {
        for (const auto col : touched_) {
            distance_[col] = kInfinity;
        }
        touched_.clear();
        heap_ = {};
        double best = std::min(limit, -a.column_price[freed]);
        relax(freed, 0.0);
        while (!heap_.empty()) {
            const auto [d, col] = heap_.top();
            heap_.pop();
            if (d > distance_[col]) {
                continue;
            }
            if (d >= best) {
                break;
            }
            best = std::min(best, d - a.column_price[col]);
            for (auto e = by_column_.begin[col]; e != by_column_.begin[col + 1]; ++e) {
                const auto r = by_column_.row[e];
                const auto held = a.column_of_row[r];
                if (held == col) {
                    continue;
                }
                const double step = d + by_column_.cost[e] - a.row_price[r] - a.column_price[col];
                if (held == kUnlinked) {  // r leaves its fallback, which costs nothing freed
                    best = std::min(best, step);
                } else {
                    relax(held, step);
                }
            }
        }
        return best;
    }

  private:
    void relax(std::uint32_t col, double d) {
        if (d < distance_[col]) {
            if (distance_[col] == kInfinity) {
                touched_.push_back(col);
            }
            distance_[col] = d;
            heap_.emplace(d, col);
        }
    }

    using Entry = std::pair<double, std::uint32_t>;
    const ByColumn& by_column_;
    std::vector<double> distance_;
    std::vector<std::uint32_t> touched_;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap_;
};

/// The regret of row r's link (r, c): a cycle back to c costs its reduced length; a path to a
/// free column frees c, and putting c to use again costs `into` (at most c's price).
double regret_of(PathSearch& search, const Assignment& a, std::size_t r, double into,
                 double limit) {
    const auto linked = a.column_of_row[r];
    return search
        .run(a, static_cast<std::uint32_t>(r), linked, limit,
             [&](std::uint32_t col, double d) {
                 if (col == linked) {
                     return d;
                 }
                 return search.owner(a, col) == kUnlinked ? d + into : kInfinity;
             })
        .second;
}

}  // namespace

std::vector<double> link_regrets(const SparseCosts& costs, const Assignment& assignment,
                                 double unlinked_cost, double limit) {
    const std::size_t rows = costs.rows();
    const std::size_t columns = assignment.row_of_column.size();
    std::vector<double> regret(rows, limit);
    const ByColumn by_column(costs, columns);
    tbb::enumerable_thread_specific<PathSearch> searches(
        [&] { return PathSearch(costs, columns, unlinked_cost); });
    tbb::enumerable_thread_specific<IntoColumnSearch> into_searches(
        [&] { return IntoColumnSearch(by_column, columns); });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows, 1024),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                          auto& search = searches.local();
                          auto& into = into_searches.local();
                          for (auto r = range.begin(); r != range.end(); ++r) {
                              const auto linked = assignment.column_of_row[r];
                              if (linked == kUnlinked) {
                                  continue;
                              }
                              const double reuse = into.run(assignment, linked, limit);
                              regret[r] = regret_of(search, assignment, r, reuse, limit);
                          }
                      });
    return regret;
}

}  // namespace granary::tracking
