#include "tools/generate/dem_neighbours.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace granary::generate::dem {
namespace {

// A uniform grid of cells at least as wide as the largest pair's reach, filled by a counting
// sort: cell c holds order[start[c] .. start[c + 1]), in ascending particle index.
class CellGrid {
  public:
    CellGrid(const std::vector<glm::dvec3>& position, double reach, const Box& box) : lo_(box.lo) {
        for (int a = 0; a < 3; ++a) {
            const double extent = std::max(box.hi[a] - box.lo[a], reach);
            dims_[a] = std::max(1, static_cast<int>(std::floor(extent / reach)));
            cell_[a] = extent / dims_[a];
        }
        start_.assign(static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]) + 1, 0);
        cell_of_.resize(position.size());
        for (std::size_t p = 0; p < position.size(); ++p) {
            cell_of_[p] = index(coords(position[p]));
            ++start_[static_cast<std::size_t>(cell_of_[p]) + 1];
        }
        for (std::size_t c = 1; c < start_.size(); ++c) {
            start_[c] += start_[c - 1];
        }
        order_.resize(position.size());
        std::vector<std::int32_t> fill(start_.begin(), start_.end() - 1);
        for (std::size_t p = 0; p < position.size(); ++p) {
            order_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of_[p])]++)] =
                static_cast<std::int32_t>(p);
        }
    }

    [[nodiscard]] std::array<int, 3> coords(const glm::dvec3& p) const {
        std::array<int, 3> c{};
        for (int a = 0; a < 3; ++a) {
            const int k = static_cast<int>(std::floor((p[a] - lo_[a]) / cell_[a]));
            c[a] = std::clamp(k, 0, dims_[a] - 1);
        }
        return c;
    }
    [[nodiscard]] int index(const std::array<int, 3>& c) const {
        return (c[2] * dims_[1] + c[1]) * dims_[0] + c[0];
    }
    [[nodiscard]] int dim(int a) const { return dims_[a]; }
    /// Calls f(j) for every particle j of cell c.
    template <typename F>
    void for_each_in(int c, F&& f) const {
        const auto begin = static_cast<std::size_t>(start_[static_cast<std::size_t>(c)]);
        const auto end = static_cast<std::size_t>(start_[static_cast<std::size_t>(c) + 1]);
        for (std::size_t k = begin; k < end; ++k) {
            f(order_[k]);
        }
    }

  private:
    glm::dvec3 lo_;
    std::array<int, 3> dims_{};
    glm::dvec3 cell_{0.0};
    std::vector<std::int32_t> start_;
    std::vector<std::int32_t> cell_of_;
    std::vector<std::int32_t> order_;
};

// Appends the pairs (i, j > i) of particle i, in ascending j.
void pairs_of(std::int32_t i, const CellGrid& grid, const std::vector<glm::dvec3>& position,
              const std::vector<double>& radius, double skin, std::vector<Pair>& out) {
    const auto ui = static_cast<std::size_t>(i);
    const auto c = grid.coords(position[ui]);
    const std::size_t first = out.size();
    for (int dz = -1; dz <= 1; ++dz) {
        for (int dy = -1; dy <= 1; ++dy) {
            for (int dx = -1; dx <= 1; ++dx) {
                const std::array<int, 3> n{c[0] + dx, c[1] + dy, c[2] + dz};
                if (n[0] < 0 || n[1] < 0 || n[2] < 0 || n[0] >= grid.dim(0) ||
                    n[1] >= grid.dim(1) || n[2] >= grid.dim(2)) {
                    continue;
                }
                grid.for_each_in(grid.index(n), [&](std::int32_t j) {
                    if (j <= i) {
                        return;
                    }
                    const auto uj = static_cast<std::size_t>(j);
                    const double reach = radius[ui] + radius[uj] + skin;
                    const glm::dvec3 d = position[ui] - position[uj];
                    if (glm::dot(d, d) < reach * reach) {
                        out.push_back({i, j, glm::dvec3{0.0}, 0.0});
                    }
                });
            }
        }
    }
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end(),
              [](const Pair& a, const Pair& b) { return a.j < b.j; });
}

// Both lists are sorted by (i, j), so one merge pass finds every surviving pair.
void carry_springs(const std::vector<Pair>& old, std::vector<Pair>& pairs) {
    std::size_t k = 0;
    for (auto& p : pairs) {
        while (k < old.size() && (old[k].i < p.i || (old[k].i == p.i && old[k].j < p.j))) {
            ++k;
        }
        if (k < old.size() && old[k].i == p.i && old[k].j == p.j) {
            p.spring = old[k].spring;
            p.root_mass = old[k].root_mass;
        }
    }
}

}  // namespace

std::vector<Pair> build_pairs(const std::vector<glm::dvec3>& position,
                              const std::vector<double>& radius, double skin, const Box& box,
                              const std::vector<Pair>& old) {
    std::vector<Pair> pairs;
    if (position.empty()) {
        return pairs;
    }
    const double largest = *std::max_element(radius.begin(), radius.end());
    const CellGrid grid(position, 2.0 * largest + skin, box);
    pairs.reserve(old.size() + old.size() / 8 + position.size());
    for (std::size_t i = 0; i < position.size(); ++i) {
        pairs_of(static_cast<std::int32_t>(i), grid, position, radius, skin, pairs);
    }
    carry_springs(old, pairs);
    return pairs;
}

}  // namespace granary::generate::dem
