#include "converters/tracking/sparse_assignment.h"

// The problem: rows (previous-step particles) and columns (next-step ones), sparse candidate
// costs c ≥ 0, each row linked to at most one column and each column to at most one row, a row
// left unlinked costing U. Give every row a private fallback column at cost U and the problem
// becomes a rectangular assignment in which every row is assigned (to a real column or to its
// own fallback) and columns may stay free.
//
// Solved by shortest augmenting paths: prices u (rows) and v (columns) keep every reduced cost
// c − u − v ≥ 0 and 0 on each link; free columns keep price 0. The start (row reduction) gives
// each row its cheapest option when that column is still free. Each row left over then runs
// Dijkstra over reduced costs along alternating paths to the nearest free column, which is
// always within U of it (its own fallback), so a search stays local to the rows that contest
// the same particles; the path is flipped and the prices of the columns it settled are lowered
// by how much nearer they were than the end. Each row's search is exact, so the linking is
// optimal once every row is placed (the prices are its certificate).
//
// The dual prices also tell what each link is worth: link_regret.cpp.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "converters/tracking/path_search.h"
#include "core/error.h"

namespace granary::tracking {
namespace {

void check_costs(const SparseCosts& costs, std::size_t columns, double unlinked) {
    if (!std::isfinite(unlinked) || unlinked <= 0.0) {
        throw ValueError(fmt::format("assignment: the unlinked cost {} is not positive", unlinked));
    }
    if (costs.row_begin.empty() || costs.row_begin.back() != costs.column.size() ||
        costs.column.size() != costs.cost.size()) {
        throw ValueError("assignment: the candidate arrays do not fit together");
    }
    for (std::size_t e = 0; e < costs.column.size(); ++e) {
        if (costs.column[e] >= columns || !std::isfinite(costs.cost[e]) || costs.cost[e] < 0.0) {
            throw ValueError(fmt::format("assignment: candidate {} (column {}, cost {}) is invalid",
                                         e, costs.column[e], costs.cost[e]));
        }
    }
}

/// Each row takes its cheapest option if that column is free; returns the rows left over.
std::vector<std::uint32_t> reduce_rows(const SparseCosts& costs, double unlinked, Assignment& a) {
    std::vector<std::uint32_t> left;
    for (std::uint32_t r = 0; r < costs.rows(); ++r) {
        double best = unlinked;
        std::uint32_t best_col = kUnlinked;
        for (auto e = costs.row_begin[r]; e != costs.row_begin[r + 1]; ++e) {
            if (costs.cost[e] < best) {
                best = costs.cost[e];
                best_col = costs.column[e];
            }
        }
        a.row_price[r] = best;
        if (best_col == kUnlinked) {
            continue;  // on its fallback, at zero reduced cost
        }
        if (a.row_of_column[best_col] == kUnlinked) {
            a.row_of_column[best_col] = r;
            a.column_of_row[r] = best_col;
        } else {
            left.push_back(r);
        }
    }
    return left;
}

/// Places `row` (held by nothing) through the shortest path to a free column.
void augment(PathSearch& search, std::size_t columns, std::uint32_t row, Assignment& a) {
    // A row left over holds its fallback in the bookkeeping (column_of_row is kUnlinked); mark
    // it as held elsewhere so that the search does not end at its own fallback at once.
    a.column_of_row[row] = kUnlinked - 1;
    const auto [end, length] =
        search.run(a, row, kUnlinked, kInfinity, [&](std::uint32_t col, double d) {
            return search.owner(a, col) == kUnlinked ? d : kInfinity;
        });
    for (const auto col : search.scanned()) {
        const double lower = length - search.distance(col);
        const auto r = search.owner(a, col);
        if (col < columns) {
            a.column_price[col] -= lower;
        } else {
            a.fallback_price[col - columns] -= lower;
        }
        a.row_price[r] += lower;
    }
    a.row_price[row] += length;
    // Flip the path: each row on it takes the column it was reached through.
    for (std::uint32_t col = end;;) {
        const auto r = search.via_row(col);
        const auto previous = a.column_of_row[r];
        a.column_of_row[r] = col < columns ? col : kUnlinked;
        if (col < columns) {
            a.row_of_column[col] = r;
        }
        if (r == row) {
            break;
        }
        col = previous == kUnlinked ? static_cast<std::uint32_t>(columns + r) : previous;
        if (col < columns) {
            a.row_of_column[col] = kUnlinked;
        }
    }
}

}  // namespace

Assignment solve_assignment(const SparseCosts& costs, std::size_t columns, double unlinked_cost) {
    check_costs(costs, columns, unlinked_cost);
    Assignment a;
    const std::size_t rows = costs.rows();
    a.column_of_row.assign(rows, kUnlinked);
    a.row_of_column.assign(columns, kUnlinked);
    a.row_price.assign(rows, 0.0);
    a.column_price.assign(columns, 0.0);
    a.fallback_price.assign(rows, 0.0);
    const auto left = reduce_rows(costs, unlinked_cost, a);
    PathSearch search(costs, columns, unlinked_cost);
    for (const auto row : left) {
        augment(search, columns, row, a);
    }
    return a;
}

}  // namespace granary::tracking
