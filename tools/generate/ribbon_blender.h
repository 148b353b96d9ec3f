#pragma once
// `ribbon-blender`: 6 mm spheres in a cylindrical-bottomed trough (500 mm long, 300 mm wide)
// stirred by two helical ribbons of opposite pitch turning at 30 rpm. The bed circulates as two
// rigid bodies separated by a one-diameter gap, so no two spheres ever overlap: a core that
// rotates about its own axis and drifts one way, a shell along the wall that drifts the other
// way. docs/cases/ribbon-blender.md gives the model.

#include "tools/generate/dem_case.h"

namespace granary::generate {

/// Fixed dimensions and rates of the ribbon blender (SI units).
struct RibbonBlenderGeometry {
    double length = 0.5;              ///< trough length along x
    double radius = 0.15;             ///< trough half-width = radius of its round bottom
    double wall_height = 0.15;        ///< height of the side walls above the axis (z = 0)
    double particle_radius = 0.003;   ///< 6 mm spheres
    double lattice_spacing = 0.0066;  ///< FCC nearest-neighbour distance, 1.1 diameters
    double wall_gap = 0.0005;         ///< clearance between a sphere and the trough
    double ribbon_width = 0.03;       ///< radial width of each ribbon
    double outer_ribbon_inner_radius = 0.11;
    double inner_ribbon_inner_radius = 0.05;
    double ribbon_pitch = 0.25;                    ///< axial advance per turn (outer +, inner −)
    double ribbon_speed = 3.14159265358979323846;  ///< rad/s (30 rpm)
    double shaft_radius = 0.02;
    double core_spin = 0.5;         ///< rad/s, rotation of the bed core
    double axial_amplitude = 0.02;  ///< m, axial excursion of core and shell
    double axial_period = 8.0;      ///< s
};

class RibbonBlender final : public DemCase {
  public:
    explicit RibbonBlender(const CaseParameters& parameters);

    [[nodiscard]] std::string_view name() const override { return "ribbon-blender"; }
    [[nodiscard]] std::string description() const override;
    [[nodiscard]] ParticleState particles(double t) const override;
    [[nodiscard]] std::vector<Surface> surfaces(double t) const override;
    [[nodiscard]] bool surfaces_move() const override { return true; }
    [[nodiscard]] double default_dt() const override { return 0.02; }

    [[nodiscard]] const RibbonBlenderGeometry& geometry() const { return g_; }
    /// Height of the free surface (the highest sphere centre at t = 0), m above the axis.
    [[nodiscard]] double free_surface() const { return free_surface_; }
    /// Centre height and radius of the rotating core's interface circle.
    [[nodiscard]] double core_centre_z() const { return core_z_; }
    [[nodiscard]] double core_radius() const { return core_radius_; }
    /// Whether a sphere of the blender's radius centred at p lies inside the trough.
    [[nodiscard]] bool inside_trough(const glm::dvec3& p) const;

  private:
    struct Site {
        glm::dvec3 position;  // at t = 0
        bool core;
    };

    RibbonBlenderGeometry g_;
    std::vector<Site> sites_;  // index i is particle id i + 1
    double free_surface_ = 0.0;
    double core_z_ = 0.0;
    double core_radius_ = 0.0;
};

}  // namespace granary::generate
