#pragma once
// `simple-shear`: plane Couette flow. A dense random packing of polydisperse spheres (radii
// 2–3 mm) in a box 0.1 × 0.05 × 0.1 m (x × y × z, periodic in x) between two plates at z = 0 and
// z = 0.1 m moves with the linear profile v_x = γ̇ (z − z₀), γ̇ = 5 1/s, z₀ = 0.05 m (the
// mid-plane, so the plates move at ∓0.25 m/s). Positions are advected exactly and wrapped into
// [0, 0.1) in x, keeping their IDs; each sphere spins at the flow's rotation rate, half its
// vorticity: ω = (0, γ̇/2, 0). Spheres at different heights slide past each other, so they
// overlap once the run has sheared the packing. The continuum truth: the linear profile, a
// granular temperature of zero. docs/cases/simple-shear.md gives the model.

#include <memory>

#include "tools/generate/dem_case.h"

namespace granary::generate {

class SimpleShear final : public DemCase {
  public:
    /// The box [0, kLength) × [0, kWidth] × [0, kHeight] (m).
    static constexpr double kLength = 0.1;
    static constexpr double kWidth = 0.05;
    static constexpr double kHeight = 0.1;
    /// Shear rate γ̇ = ∂v_x/∂z (1/s).
    static constexpr double kShearRate = 5.0;
    /// Height of the plane at rest (m).
    static constexpr double kRestHeight = 0.05;
    static constexpr double kRadiusMin = 0.002;
    static constexpr double kRadiusMax = 0.003;

    /// Packs the box (about a second for the default 3,900 spheres).
    explicit SimpleShear(const CaseParameters& parameters);

    [[nodiscard]] std::string_view name() const override { return "simple-shear"; }
    [[nodiscard]] std::string description() const override;
    [[nodiscard]] ParticleState particles(double t) const override;
    /// The two plates (quad4, normals out of the box); they slide within their own planes, so
    /// their geometry never changes.
    [[nodiscard]] std::vector<Surface> surfaces(double t) const override;
    [[nodiscard]] bool surfaces_move() const override { return false; }
    [[nodiscard]] double default_dt() const override { return 0.01; }

    /// The exact velocity field (γ̇ (z − z₀), 0, 0) (m/s) at any point p.
    [[nodiscard]] static glm::dvec3 velocity(const glm::dvec3& p);
    /// Every sphere's angular velocity, half the vorticity: (0, γ̇/2, 0) (rad/s).
    [[nodiscard]] static glm::dvec3 angular_velocity();
    /// Where a point at p0 at t = 0 is at t: p0 + velocity(p0) t, x wrapped into [0, kLength).
    [[nodiscard]] static glm::dvec3 position(const glm::dvec3& p0, double t);
    /// The packing's largest relative overlap at t = 0, at most 1e-4.
    [[nodiscard]] double max_relative_overlap() const;
    /// The solids' volume over the box's.
    [[nodiscard]] double solid_fraction() const;

  private:
    struct Impl;
    std::shared_ptr<const Impl> impl_;
};

}  // namespace granary::generate
