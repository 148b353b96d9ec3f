#pragma once
// Analytic vector fields built as voxel grids, for the streamline tests and benchmark: the
// voxels of an index box whose centres pass a test, each holding the field at its centre.

#include <array>
#include <functional>
#include <memory>
#include <string>

#include "formats/vdb/voxel_grid.h"

namespace granary::testing {

using Vec3 = std::array<double, 3>;

/// The voxels of [lo, hi] (inclusive) whose centres `active` accepts.
std::shared_ptr<const grid::LeafTopology> make_topology(
    double voxel_size, const grid::Coord& lo, const grid::Coord& hi,
    const std::function<bool(const Vec3&)>& active);

/// A grid over `topology` holding `value` at each active voxel's centre (the first
/// `components` of it).
grid::VoxelGrid fill_grid(std::string name, std::shared_ptr<const grid::LeafTopology> topology,
                          int components, const std::function<Vec3(const Vec3&)>& value);

/// A rigid rotation about the axis through (cx, cy) parallel to z: v = ω ẑ × (p − c), over the
/// annulus r_in ≤ r ≤ r_out, |z| ≤ half_height.
struct RotationField {
    double omega = 2.0;
    double cx = 0.013;
    double cy = -0.021;
    double voxel_size = 0.1;
    double r_in = 1.0;
    double r_out = 4.0;
    double half_height = 0.5;

    [[nodiscard]] Vec3 velocity(const Vec3& p) const {
        return {-omega * (p[1] - cy), omega * (p[0] - cx), 0.0};
    }
    [[nodiscard]] double radius(const Vec3& p) const;
    /// The grid, named `name`.
    [[nodiscard]] grid::VoxelGrid grid(const std::string& name = "velocity") const;
};

}  // namespace granary::testing
