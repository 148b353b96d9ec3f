#include "converters/tracking/sparse_assignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/error.h"

namespace granary::tracking {
namespace {

constexpr double kNoEdge = std::numeric_limits<double>::infinity();

/// A dense cost table (kNoEdge where there is no candidate) as SparseCosts.
SparseCosts sparse(const std::vector<std::vector<double>>& table) {
    SparseCosts c;
    for (const auto& row : table) {
        for (std::size_t k = 0; k < row.size(); ++k) {
            if (row[k] != kNoEdge) {
                c.column.push_back(static_cast<std::uint32_t>(k));
                c.cost.push_back(row[k]);
            }
        }
        c.row_begin.push_back(static_cast<std::uint32_t>(c.column.size()));
    }
    return c;
}

/// The least total cost, by trying every linking (rows × subsets of columns).
double exhaustive(const std::vector<std::vector<double>>& table, std::size_t columns,
                  double unlinked, std::size_t row = 0, unsigned used = 0) {
    if (row == table.size()) {
        return 0.0;
    }
    double best = unlinked + exhaustive(table, columns, unlinked, row + 1, used);
    for (std::size_t k = 0; k < columns; ++k) {
        if ((used & (1U << k)) == 0 && table[row][k] != kNoEdge) {
            best = std::min(best, table[row][k] + exhaustive(table, columns, unlinked, row + 1,
                                                             used | (1U << k)));
        }
    }
    return best;
}

double total(const std::vector<std::vector<double>>& table, const Assignment& a, double unlinked) {
    double sum = 0.0;
    for (std::size_t r = 0; r < table.size(); ++r) {
        sum += a.column_of_row[r] == kUnlinked ? unlinked : table[r][a.column_of_row[r]];
    }
    return sum;
}

TEST(SparseAssignment, MatchesAnExhaustiveSearchOnRandomProblems) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> cost(0.0, 1.5);
    std::bernoulli_distribution edge(0.45);
    std::uniform_int_distribution<std::size_t> size(1, 7);
    for (int trial = 0; trial < 400; ++trial) {
        const std::size_t rows = size(rng);
        const std::size_t columns = size(rng);
        std::vector<std::vector<double>> table(rows, std::vector<double>(columns, kNoEdge));
        for (auto& row : table) {
            for (auto& c : row) {
                c = edge(rng) ? (trial % 2 == 0 ? std::round(cost(rng) * 8.0) / 8.0 : cost(rng))
                              : kNoEdge;  // ties too, on even trials
            }
        }
        const double unlinked = 1.0;
        const auto a = solve_assignment(sparse(table), columns, unlinked);
        ASSERT_NEAR(total(table, a, unlinked), exhaustive(table, columns, unlinked), 1e-12)
            << "trial " << trial;
        // The prices prove it: no reduced cost below 0, none above 0 on a link.
        for (std::size_t r = 0; r < rows; ++r) {
            for (std::size_t k = 0; k < columns; ++k) {
                if (table[r][k] == kNoEdge) {
                    continue;
                }
                const double reduced = table[r][k] - a.row_price[r] - a.column_price[k];
                ASSERT_GE(reduced, -1e-12) << "trial " << trial << " row " << r << " col " << k;
                if (a.column_of_row[r] == k) {
                    ASSERT_NEAR(reduced, 0.0, 1e-12) << "trial " << trial;
                }
            }
            const double fallback = unlinked - a.row_price[r] - a.fallback_price[r];
            ASSERT_GE(fallback, -1e-12) << "trial " << trial << " row " << r;
        }
        for (std::size_t k = 0; k < columns; ++k) {
            ASSERT_LE(a.column_price[k], 0.0);
            if (a.row_of_column[k] == kUnlinked) {
                ASSERT_EQ(a.column_price[k], 0.0);
            }
        }
        // One-to-one, and the two directions agree.
        for (std::size_t r = 0; r < rows; ++r) {
            if (a.column_of_row[r] != kUnlinked) {
                ASSERT_EQ(a.row_of_column[a.column_of_row[r]], r);
            }
        }
        std::size_t linked_columns = 0;
        for (std::size_t k = 0; k < columns; ++k) {
            linked_columns += a.row_of_column[k] != kUnlinked ? 1 : 0;
        }
        ASSERT_EQ(linked_columns, static_cast<std::size_t>(std::count_if(
                                      a.column_of_row.begin(), a.column_of_row.end(),
                                      [](std::uint32_t k) { return k != kUnlinked; })));
    }
}

TEST(SparseAssignment, RegretIsTheCostOfTheBestLinkingWithoutTheLink) {
    // Dense random tables (5 × 5, half the pairs candidates), where forbidding a link often
    // moves two paths: one from its row, one into its freed column.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> cost(0.0, 1.5);
    std::bernoulli_distribution edge(0.5);
    std::size_t links = 0;
    for (int trial = 0; trial < 200; ++trial) {
        const std::size_t rows = 5;
        const std::size_t columns = 5;
        std::vector<std::vector<double>> table(rows, std::vector<double>(columns, kNoEdge));
        for (auto& row : table) {
            for (auto& c : row) {
                c = edge(rng) ? cost(rng) : kNoEdge;
            }
        }
        const auto a = solve_assignment(sparse(table), columns, 1.0);
        const double best = total(table, a, 1.0);
        const auto regret = link_regrets(sparse(table), a, 1.0, 10.0);
        for (std::size_t r = 0; r < rows; ++r) {
            if (a.column_of_row[r] == kUnlinked) {
                EXPECT_EQ(regret[r], 10.0);
                continue;
            }
            auto without = table;
            without[r][a.column_of_row[r]] = kNoEdge;
            EXPECT_NEAR(regret[r], exhaustive(without, columns, 1.0) - best, 1e-9)
                << "trial " << trial << " row " << r;
            ++links;
        }
    }
    EXPECT_GT(links, 500U);
}

TEST(SparseAssignment, RegretStopsAtTheLimit) {
    const std::vector<std::vector<double>> table{{0.0, 0.9}, {0.9, 0.0}};
    const auto a = solve_assignment(sparse(table), 2, 1.0);
    // Without a link its row is best left unlinked (1.0), cheaper than the cross (1.8).
    EXPECT_EQ(link_regrets(sparse(table), a, 1.0, 10.0), (std::vector<double>{1.0, 1.0}));
    EXPECT_EQ(link_regrets(sparse(table), a, 1.0, 0.5), (std::vector<double>{0.5, 0.5}));
}

TEST(SparseAssignment, TakesTheGlobalOptimumWhereGreedyWouldNot) {
    // Greedy takes 0→0 (0.1) and is left with 1→1 (0.9): 1.0. The optimum crosses: 0.2 + 0.3.
    const std::vector<std::vector<double>> table{{0.1, 0.2}, {0.3, 0.9}};
    const auto a = solve_assignment(sparse(table), 2, 1.0);
    EXPECT_EQ(a.column_of_row, (std::vector<std::uint32_t>{1, 0}));
}

TEST(SparseAssignment, LeavesARowUnlinkedWhenThatIsCheaper) {
    // Linking both (0→1, 1→0) costs 0.6 + 0.9 = 1.5; linking only 0→0 costs 0.1 + the unlinked
    // cost of row 1.
    const std::vector<std::vector<double>> table{{0.1, 0.6}, {0.9, kNoEdge}};
    const auto a = solve_assignment(sparse(table), 2, 1.0);
    EXPECT_EQ(a.column_of_row, (std::vector<std::uint32_t>{0, kUnlinked}));
    EXPECT_EQ(a.row_of_column, (std::vector<std::uint32_t>{0, kUnlinked}));
    const auto b = solve_assignment(sparse(table), 2, 2.0);
    EXPECT_EQ(b.column_of_row, (std::vector<std::uint32_t>{1, 0}));
}

TEST(SparseAssignment, RejectsInvalidCosts) {
    auto c = sparse({{0.5, -0.1}});
    EXPECT_THROW(solve_assignment(c, 2, 1.0), ValueError);
    c = sparse({{0.5, 0.1}});
    EXPECT_THROW(solve_assignment(c, 1, 1.0), ValueError);  // column 1 out of range
    EXPECT_THROW(solve_assignment(c, 2, 0.0), ValueError);
    c.cost[0] = std::nan("");
    EXPECT_THROW(solve_assignment(c, 2, 1.0), ValueError);
}

}  // namespace
}  // namespace granary::tracking
