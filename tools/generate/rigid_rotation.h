#pragma once
// `rigid-rotation`: a dense random packing of polydisperse spheres (radii 2–3 mm) filling a
// cylinder (radius 0.1 m, height 0.05 m, axis z through the origin) that turns rigidly, with
// its wall and base, at ω = 2 rad/s about +z. Positions rotate exactly; every particle's
// velocity is ω × r and its angular velocity ω. The continuum truth for coarse-graining: the
// velocity field ω × r, a granular temperature of zero. docs/cases/rigid-rotation.md gives the
// model.

#include <memory>

#include "tools/generate/dem_case.h"

namespace granary::generate {

class RigidRotation final : public DemCase {
  public:
    /// Cylinder radius (m).
    static constexpr double kCylinderRadius = 0.1;
    /// Cylinder height (m); the base lies at z = 0.
    static constexpr double kCylinderHeight = 0.05;
    /// Rotation rate about +z (rad/s).
    static constexpr double kOmega = 2.0;
    static constexpr double kRadiusMin = 0.002;
    static constexpr double kRadiusMax = 0.003;

    /// Packs the cylinder (2–3 s for the default 12,000 spheres on one core).
    explicit RigidRotation(const CaseParameters& parameters);

    [[nodiscard]] std::string_view name() const override { return "rigid-rotation"; }
    [[nodiscard]] std::string description() const override;
    [[nodiscard]] ParticleState particles(double t) const override;
    /// The cylinder wall and base (both quad4), turned by ω t.
    [[nodiscard]] std::vector<Surface> surfaces(double t) const override;
    [[nodiscard]] bool surfaces_move() const override { return true; }
    [[nodiscard]] double default_dt() const override { return 0.01; }

    /// The angular velocity vector ω (rad/s): (0, 0, kOmega).
    [[nodiscard]] static glm::dvec3 angular_velocity();
    /// The exact velocity field ω × p (m/s) at any point p, inside the cylinder or not.
    [[nodiscard]] static glm::dvec3 velocity(const glm::dvec3& p);
    /// p(0) turned about the z axis by ω t: where a point of the body at p0 at t = 0 is at t.
    [[nodiscard]] static glm::dvec3 position(const glm::dvec3& p0, double t);
    /// The packing's largest relative overlap (r_i + r_j − d) / (r_i + r_j), at most 1e-4.
    [[nodiscard]] double max_relative_overlap() const;
    /// The solids' volume over the cylinder's.
    [[nodiscard]] double solid_fraction() const;

  private:
    struct Impl;
    std::shared_ptr<const Impl> impl_;
};

}  // namespace granary::generate
