#include "filters/continuum/cg_reach.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>

namespace granary::continuum::detail {
namespace {

using grid::Coord;
using grid::kLeafDim;
using grid::kLeafLog2;

// Indices are far inside int32 (coarse_grain checks them), so the shift floors.
std::int32_t leaf_of(std::int32_t v) {
    return v >> kLeafLog2;
}

// A box of leaves (in leaf units) and one flag per leaf: where one cell's particles can reach.
class LeafMarks {
  public:
    LeafMarks(const std::array<std::int32_t, 3>& lo, const std::array<std::int32_t, 3>& hi)
        : lo_(lo) {
        for (int a = 0; a < 3; ++a) {
            dim_[a] = std::max(0, hi[a] - lo[a] + 1);
        }
        marks_.assign(static_cast<std::size_t>(dim_[0]) * dim_[1] * dim_[2], 0);
    }
    void mark(std::int32_t i, std::int32_t j, std::int32_t k) {
        marks_[(static_cast<std::size_t>(i - lo_[0]) * dim_[1] + (j - lo_[1])) * dim_[2] +
               (k - lo_[2])] = 1;
    }
    void append_to(std::vector<Coord>& out) const {
        std::size_t n = 0;
        for (std::int32_t i = 0; i < dim_[0]; ++i) {
            for (std::int32_t j = 0; j < dim_[1]; ++j) {
                for (std::int32_t k = 0; k < dim_[2]; ++k, ++n) {
                    if (marks_[n] != 0) {
                        out.push_back({(lo_[0] + i) * kLeafDim, (lo_[1] + j) * kLeafDim,
                                       (lo_[2] + k) * kLeafDim});
                    }
                }
            }
        }
    }

  private:
    std::array<std::int32_t, 3> lo_;
    std::array<std::int32_t, 3> dim_{};
    std::vector<std::uint8_t> marks_;
};

// Along one axis, the leaves a particle reaches and the squared distance from it to the nearest
// voxel centre of each within the reach. Left uninitialised beyond `count`: this is made per
// particle.
struct AxisLeaves {
    static constexpr int kMax = 10;  // the reach spans at most 61 voxels: 9 leaves
    std::int32_t first;
    int count;
    std::array<double, kMax> d2;
};

// False when the particle reaches no voxel of the box along this axis.
bool axis_leaves(double x, const ReachSettings& s, double inv_h, int a, AxisLeaves& out) {
    const auto range = reach_range(x, s.reach, inv_h, s.box_lo[a], s.box_hi[a]);
    if (range[0] > range[1]) {
        return false;
    }
    out.first = leaf_of(range[0]);
    out.count = leaf_of(range[1]) - out.first + 1;
    const auto nearest = grid::nearest_index(x * inv_h);
    for (int n = 0; n < out.count; ++n) {
        const std::int32_t leaf = (out.first + n) * kLeafDim;
        const auto t =
            std::clamp(nearest, std::max(range[0], leaf), std::min(range[1], leaf + kLeafDim - 1));
        const double d = t * s.voxel_size - x;
        out.d2[static_cast<std::size_t>(n)] = d * d;
    }
    return true;
}

// Marks the leaves of one particle's reach that hold a voxel centre within it: the nearest
// centre of a leaf's box is nearest along each axis separately.
void mark_particle(const float* x, const ReachSettings& s, double inv_h, double r2,
                   LeafMarks& marks) {
    std::array<AxisLeaves, 3> axes;  // NOLINT(cppcoreguidelines-pro-type-member-init): filled
    for (int a = 0; a < 3; ++a) {
        if (!axis_leaves(x[a], s, inv_h, a, axes[a])) {
            return;
        }
    }
    for (int i = 0; i < axes[0].count; ++i) {
        for (int j = 0; j < axes[1].count; ++j) {
            const double dxy = axes[0].d2[i] + axes[1].d2[j];
            for (int k = 0; k < axes[2].count; ++k) {
                if (dxy + axes[2].d2[k] < r2) {
                    marks.mark(axes[0].first + i, axes[1].first + j, axes[2].first + k);
                }
            }
        }
    }
}

// The leaves one cell's particles reach.
void cell_leaves(std::span<const float> xyz, std::uint32_t first, std::uint32_t last,
                 const ReachSettings& s, std::vector<Coord>& out) {
    // Every particle of the cell has its nearest voxel in the cell's block, so its reach lies
    // within the block grown by the reach (in voxels) and one voxel.
    const auto grow = static_cast<std::int32_t>(std::ceil(s.reach / s.voxel_size)) + 1;
    std::array<std::int32_t, 3> lo{};
    std::array<std::int32_t, 3> hi{};
    const auto* x = &xyz[3 * static_cast<std::size_t>(first)];
    const Coord block = block_origin(grid::nearest_index(x[0] / s.voxel_size),
                                     grid::nearest_index(x[1] / s.voxel_size),
                                     grid::nearest_index(x[2] / s.voxel_size));
    for (int a = 0; a < 3; ++a) {
        lo[a] = leaf_of(std::max(block[a] - grow, s.box_lo[a]));
        hi[a] = leaf_of(std::min(block[a] + kBlockDim - 1 + grow, s.box_hi[a]));
    }
    LeafMarks marks(lo, hi);
    const double r2 = s.reach * s.reach * (1.0 + 1e-9);
    const double inv_h = 1.0 / s.voxel_size;
    for (auto k = first; k < last; ++k) {
        mark_particle(&xyz[3 * static_cast<std::size_t>(k)], s, inv_h, r2, marks);
    }
    marks.append_to(out);
}

bool by_block_then_origin(const Coord& a, const Coord& b) {
    const Coord ba = block_origin(a[0], a[1], a[2]);
    const Coord bb = block_origin(b[0], b[1], b[2]);
    return ba != bb ? ba < bb : a < b;
}

}  // namespace

std::vector<Coord> reached_leaves(std::span<const float> xyz,
                                  const std::vector<std::pair<std::uint32_t, std::uint32_t>>& cells,
                                  const ReachSettings& s) {
    tbb::enumerable_thread_specific<std::vector<Coord>> found;
    tbb::parallel_for(std::size_t{0}, cells.size(), [&](std::size_t c) {
        cell_leaves(xyz, cells[c].first, cells[c].second, s, found.local());
    });
    std::vector<Coord> out;
    for (const auto& f : found) {
        out.insert(out.end(), f.begin(), f.end());
    }
    // Neighbouring cells reach the same leaves.
    tbb::parallel_sort(out.begin(), out.end(), by_block_then_origin);
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

}  // namespace granary::continuum::detail
