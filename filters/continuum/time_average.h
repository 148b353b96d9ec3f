#pragma once
// Time averages of coarse-grained fields over consecutive steps (the steady-flow averages CG
// users take): the average of the per-step fields, accumulated step by step into running sums
// over the union of their active voxels, so memory does not grow with the number of steps.
//
// Densities and fluxes (number_density, density, solid_fraction, momentum, kinetic stress and
// pressure) average over every step, 0 where a step has no particle within reach. Intensive
// fields (velocity, granular_temperature, angular_velocity, mean:ATTR) are undefined where a
// step has no particle: they average over the steps in which the voxel is active.

#include <map>
#include <string>
#include <vector>

#include "filters/continuum/coarse_grain.h"

namespace granary::continuum {

class TimeAverage {
  public:
    /// For grids named as coarse_grain names those of `fields`, of voxel size `voxel_size`.
    TimeAverage(const std::vector<FieldRequest>& fields, double voxel_size);
    /// For any grids, named `names` (all intensive or not); components come from the first add.
    /// Fluid grids are intensive: a gas velocity is undefined outside the mesh.
    TimeAverage(std::vector<std::string> names, bool intensive, double voxel_size);

    /// Adds one step's grids (as coarse_grain returns them for the same fields).
    void add(const std::vector<grid::VoxelGrid>& step);
    /// The averages of the steps added so far (at least one), on their union topology.
    [[nodiscard]] std::vector<grid::VoxelGrid> result() const;
    [[nodiscard]] std::size_t steps() const { return steps_; }

  private:
    struct Leaf {
        grid::ActiveMask mask;
        std::vector<std::uint16_t> active_steps;  // per voxel
        std::vector<std::vector<double>> sums;    // per grid: 512 × components
    };
    Leaf& leaf_at(const grid::Coord& origin);

    std::vector<std::string> names_;
    std::vector<int> components_;
    std::vector<bool> intensive_;
    double voxel_size_;
    std::map<grid::Coord, Leaf> leaves_;
    std::size_t steps_ = 0;
};

/// The steps [first, last] of a window of `width` steps centred on `step`, shifted to lie
/// within a store of `count` steps (so that every output averages `width` steps when the store
/// has that many). Throws ValueError for width 0.
std::pair<std::size_t, std::size_t> window_around(std::size_t step, std::size_t width,
                                                  std::size_t count);

}  // namespace granary::continuum
