#pragma once
// Streamlines of a continuum velocity grid (a coarse-grained Vec3s grid): curves tangent to the
// field, integrated from seed points with the adaptive Dormand–Prince RK45 scheme over the
// trilinearly sampled grid. Integration runs along arc length (the field's direction, as
// vtkStreamTracer does), so steps are lengths in voxels whatever the speed; the time a particle
// moving with the field would take is integrated beside it. docs/streamlines.md states the
// rules; the output follows vtkStreamTracer's (streamline_vtp.h).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "filters/continuum/streamline_seeds.h"
#include "formats/vdb/voxel_grid.h"

namespace granary::filters {

/// Which way from each seed.
enum class Direction { forward, backward, both };

/// Why a streamline ended, numbered as vtkStreamTracer's ReasonForTermination.
enum class Termination : std::int32_t {
    /// The next step would sample where the field is not defined: fewer than 8 of the voxels
    /// around the point are active (this includes leaving the grid).
    out_of_domain = 1,
    /// A sample of the field is not finite.
    unexpected_value = 3,
    /// The arc length reached the maximum length.
    out_of_length = 4,
    /// The maximum number of steps was taken.
    out_of_steps = 5,
    /// The speed fell to the minimum speed or below.
    stagnation = 6,
};

/// How far and how finely to integrate. Lengths of steps are in voxels, the maximum length
/// in world units.
struct StreamlineOptions {
    Direction direction = Direction::both;
    /// Speeds at or below this end a line (vtkStreamTracer's terminal speed).
    double min_speed = 1e-12;
    /// Arc length of a line, world units; 0 means the diagonal of the field's active voxels.
    double max_length = 0.0;
    std::uint64_t max_steps = 2000;
    /// The largest estimated local error of a step, in voxels.
    double tolerance = 1e-6;
    double initial_step = 0.2;
    double min_step = 0.01;
    double max_step = 0.5;
};

/// Throws ValueError naming the option that is out of range.
void check_options(const StreamlineOptions& options);

/// The diagonal of the active voxels' centres, world units (0 when none is active).
[[nodiscard]] double active_diagonal(const grid::VoxelGrid& field);

/// One integrated line: its points from the seed on, with the field and the signed time there.
struct Streamline {
    std::uint32_t seed = 0;
    bool backward = false;
    Termination reason = Termination::out_of_domain;
    std::vector<Point3> points;
    /// The field at each point (the sample the next step starts from).
    std::vector<std::array<float, 3>> vectors;
    /// Time from the seed at each point, negative backward (vtkStreamTracer's IntegrationTime).
    std::vector<double> time;
    /// Arc length integrated, world units.
    double length = 0.0;
    std::uint64_t steps = 0;
    std::uint64_t rejected_steps = 0;
};

/// The line from `seed` (numbered `seed_id`) forward or backward. `options.max_length` must be
/// set (> 0). A seed outside the field or below the minimum speed gives a one-point line.
[[nodiscard]] Streamline trace_streamline(const grid::VoxelGrid& field, const Point3& seed,
                                          std::uint32_t seed_id, bool backward,
                                          const StreamlineOptions& options);

struct StreamlineSet {
    /// As vtkStreamTracer orders them: every seed's forward line, then every seed's backward
    /// line; lines of fewer than two points are left out, as it leaves them out.
    std::vector<Streamline> lines;
    /// Seeds none of whose lines has two points (outside the field, or stagnant there).
    std::uint64_t dead_seeds = 0;
    /// The maximum length used, world units.
    double max_length = 0.0;
};

/// Every seed's lines in the options' directions, in parallel; `progress` draws a bar. Throws
/// ValueError when the field is not a 3-component grid or an option is out of range.
[[nodiscard]] StreamlineSet trace_streamlines(const grid::VoxelGrid& field,
                                              std::span<const Point3> seeds,
                                              const StreamlineOptions& options,
                                              bool progress = false);

/// `grid` (component 0) sampled trilinearly at every point of `lines`, in order.
[[nodiscard]] std::vector<float> sample_along(const grid::VoxelGrid& grid,
                                              const std::vector<Streamline>& lines);

}  // namespace granary::filters
