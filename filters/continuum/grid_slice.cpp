#include "filters/continuum/grid_slice.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "core/error.h"

namespace granary::continuum {
namespace {

using Vec3 = std::array<double, 3>;

double dot(const Vec3& a, const Vec3& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// An orthonormal frame (u, v, n) with u × v = n, so that triangles counter-clockwise in (u, v)
// face along n. u is the axis least aligned with n, made perpendicular to it: an axis-aligned
// plane gets axis-aligned lattice rows, whose points are voxel centres when the origin is one.
struct PlaneFrame {
    Vec3 origin{};
    Vec3 u{};
    Vec3 v{};
    Vec3 n{};
};

PlaneFrame plane_frame(const Vec3& origin, const Vec3& normal) {
    const double length = std::sqrt(dot(normal, normal));
    if (!(length > 0.0) || !std::isfinite(length)) {
        throw ValueError(fmt::format("slice normal ({}, {}, {}) must be nonzero and finite",
                                     normal[0], normal[1], normal[2]));
    }
    if (!std::all_of(origin.begin(), origin.end(), [](double x) { return std::isfinite(x); })) {
        throw ValueError(fmt::format("slice origin ({}, {}, {}) must be finite", origin[0],
                                     origin[1], origin[2]));
    }
    PlaneFrame f;
    f.origin = origin;
    f.n = {normal[0] / length, normal[1] / length, normal[2] / length};
    int axis = 0;
    for (int a = 1; a < 3; ++a) {
        if (std::abs(f.n[a]) < std::abs(f.n[axis])) {
            axis = a;
        }
    }
    Vec3 e{};
    e[axis] = 1.0;
    const double along = dot(e, f.n);
    Vec3 u{e[0] - along * f.n[0], e[1] - along * f.n[1], e[2] - along * f.n[2]};
    const double u_length = std::sqrt(dot(u, u));
    f.u = {u[0] / u_length, u[1] / u_length, u[2] / u_length};
    f.v = cross(f.n, f.u);
    return f;
}

// Lattice point (a, b) of the plane, one voxel apart.
struct LatticeIndex {
    std::int64_t a = 0;
    std::int64_t b = 0;
};

std::uint64_t lattice_key(std::int64_t a, std::int64_t b) {
    return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
           static_cast<std::uint32_t>(b);
}

class SliceBuilder {
  public:
    SliceBuilder(const grid::VoxelGrid& grid, const PlaneFrame& frame)
        : grid_(grid), frame_(frame), h_(grid.voxel_size()) {}

    void add_leaf(const grid::Coord& leaf) {
        if (!plane_crosses(leaf)) {
            return;
        }
        const auto [lo, hi] = lattice_range(leaf);
        for (std::int64_t a = lo.a; a <= hi.a; ++a) {
            for (std::int64_t b = lo.b; b <= hi.b; ++b) {
                add_point_if_in_leaf(leaf, a, b);
            }
        }
    }

    SliceMesh triangulate() {
        for (std::size_t n = 0; n < lattice_.size(); ++n) {
            const auto [a, b] = lattice_[n];
            const auto right = find(a + 1, b);
            const auto up = find(a, b + 1);
            const auto diagonal = find(a + 1, b + 1);
            const auto self = static_cast<std::uint32_t>(n);
            if (right && diagonal) {
                mesh_.triangles.push_back({self, *right, *diagonal});
            }
            if (diagonal && up) {
                mesh_.triangles.push_back({self, *diagonal, *up});
            }
        }
        return std::move(mesh_);
    }

  private:
    Vec3 point(std::int64_t a, std::int64_t b) const {
        const double da = static_cast<double>(a) * h_;
        const double db = static_cast<double>(b) * h_;
        return {frame_.origin[0] + da * frame_.u[0] + db * frame_.v[0],
                frame_.origin[1] + da * frame_.u[1] + db * frame_.v[1],
                frame_.origin[2] + da * frame_.u[2] + db * frame_.v[2]};
    }

    // The world box of the points whose trilinear base voxel lies in the leaf: every point whose
    // eight corners are active has its base (floor) voxel in some leaf, and in exactly one.
    std::array<Vec3, 8> leaf_box_corners(const grid::Coord& leaf) const {
        std::array<Vec3, 8> corners{};
        for (int c = 0; c < 8; ++c) {
            for (int axis = 0; axis < 3; ++axis) {
                const int up = (c >> axis) & 1;
                corners[c][axis] = (leaf[axis] + up * grid::kLeafDim) * h_;
            }
        }
        return corners;
    }

    bool plane_crosses(const grid::Coord& leaf) const {
        double lo = std::numeric_limits<double>::infinity();
        double hi = -lo;
        for (const auto& c : leaf_box_corners(leaf)) {
            const Vec3 d{c[0] - frame_.origin[0], c[1] - frame_.origin[1], c[2] - frame_.origin[2]};
            const double s = dot(d, frame_.n);
            lo = std::min(lo, s);
            hi = std::max(hi, s);
        }
        return lo <= 0.0 && hi >= 0.0;
    }

    std::pair<LatticeIndex, LatticeIndex> lattice_range(const grid::Coord& leaf) const {
        double a_lo = std::numeric_limits<double>::infinity();
        double a_hi = -a_lo;
        double b_lo = a_lo;
        double b_hi = -a_lo;
        for (const auto& c : leaf_box_corners(leaf)) {
            const Vec3 d{c[0] - frame_.origin[0], c[1] - frame_.origin[1], c[2] - frame_.origin[2]};
            const double a = dot(d, frame_.u) / h_;
            const double b = dot(d, frame_.v) / h_;
            a_lo = std::min(a_lo, a);
            a_hi = std::max(a_hi, a);
            b_lo = std::min(b_lo, b);
            b_hi = std::max(b_hi, b);
        }
        return {{static_cast<std::int64_t>(std::floor(a_lo)),
                 static_cast<std::int64_t>(std::floor(b_lo))},
                {static_cast<std::int64_t>(std::ceil(a_hi)),
                 static_cast<std::int64_t>(std::ceil(b_hi))}};
    }

    void add_point_if_in_leaf(const grid::Coord& leaf, std::int64_t a, std::int64_t b) {
        const Vec3 p = point(a, b);
        std::array<std::int32_t, 3> base{};
        for (int axis = 0; axis < 3; ++axis) {
            base[axis] = static_cast<std::int32_t>(std::floor(p[axis] / h_));
        }
        if (grid::leaf_origin(base[0], base[1], base[2]) != leaf) {
            return;
        }
        const auto s = grid::sample_trilinear(grid_, p);
        if (s.active_corners != 8) {
            return;
        }
        double square = 0.0;
        for (int c = 0; c < grid_.components; ++c) {
            square += static_cast<double>(s.value[c]) * s.value[c];
        }
        const float value =
            grid_.components == 1 ? s.value[0] : static_cast<float>(std::sqrt(square));
        index_.emplace(lattice_key(a, b), static_cast<std::uint32_t>(lattice_.size()));
        lattice_.push_back({a, b});
        mesh_.vertices.push_back(
            {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])});
        mesh_.values.push_back(value);
    }

    std::optional<std::uint32_t> find(std::int64_t a, std::int64_t b) const {
        const auto it = index_.find(lattice_key(a, b));
        if (it == index_.end()) {
            return std::nullopt;
        }
        return it->second;
    }

    const grid::VoxelGrid& grid_;
    PlaneFrame frame_;
    double h_;
    SliceMesh mesh_;
    std::vector<LatticeIndex> lattice_;
    std::unordered_map<std::uint64_t, std::uint32_t> index_;
};

}  // namespace

SliceMesh slice_grid(const grid::VoxelGrid& grid, const std::array<double, 3>& origin,
                     const std::array<double, 3>& normal) {
    grid.validate();
    const PlaneFrame frame = plane_frame(origin, normal);
    SliceBuilder builder(grid, frame);
    const auto& origins = grid.topology->origins();
    const auto& masks = grid.topology->masks();
    for (std::size_t n = 0; n < origins.size(); ++n) {
        if (masks[n].any()) {
            builder.add_leaf(origins[n]);
        }
    }
    return builder.triangulate();
}

}  // namespace granary::continuum
