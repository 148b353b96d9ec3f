#pragma once
// The optimal one-to-one linking of two particle sets from sparse candidate costs, where a
// particle may also stay unlinked (it ended, or it was born) at a fixed cost: a rectangular
// linear assignment problem, solved exactly by shortest augmenting paths (Hungarian method with
// Dijkstra on reduced costs). sparse_assignment.cpp says how.

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace granary::tracking {

/// Candidate links by row (previous-step particle), compressed: row r's candidates are
/// column[row_begin[r] … row_begin[r + 1]) with their costs. Costs are finite and ≥ 0.
struct SparseCosts {
    std::vector<std::uint32_t> row_begin{0};
    std::vector<std::uint32_t> column;
    std::vector<double> cost;

    [[nodiscard]] std::size_t rows() const { return row_begin.size() - 1; }
};

constexpr std::uint32_t kUnlinked = std::numeric_limits<std::uint32_t>::max();

/// An optimal linking and the dual prices that prove it optimal.
struct Assignment {
    std::vector<std::uint32_t> column_of_row;  ///< kUnlinked where the row stays unlinked
    std::vector<std::uint32_t> row_of_column;  ///< kUnlinked where the column stays unlinked
    /// Duals: every candidate's reduced cost c − row_price − column_price is ≥ 0 and 0 on each
    /// link; an unlinked row's price is `unlinked_cost` less its own fallback's price.
    std::vector<double> row_price;
    std::vector<double> column_price;
    std::vector<double> fallback_price;  ///< per row: the price of staying unlinked
};

/// Links rows to columns one-to-one, minimising the sum of the links' costs plus
/// `unlinked_cost` for every row left unlinked (columns left unlinked cost nothing: add a
/// column's share to its rows' costs instead). Throws ValueError for a cost that is negative
/// or not finite, a column out of range, or a non-positive unlinked cost.
Assignment solve_assignment(const SparseCosts& costs, std::size_t columns, double unlinked_cost);

/// For each linked row, how much more than `assignment` the best linking without its link
/// costs (its regret), found up to `limit`: the links whose regret is small are the ones a
/// small error in the costs could change. Unlinked rows, and regrets of `limit` or more, give
/// `limit`. Rows are searched in parallel; link_regret.cpp says how.
std::vector<double> link_regrets(const SparseCosts& costs, const Assignment& assignment,
                                 double unlinked_cost, double limit);

}  // namespace granary::tracking
