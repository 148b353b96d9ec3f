#pragma once
// `rotating-drum`: a horizontal drum (axis y, gravity −z) 35 % full of polydisperse spheres,
// turning fast enough to roll and cascade: a passive region turns with the drum and a flowing
// layer avalanches down the free surface. Unlike the analytic cases, the particles come from a
// real soft-sphere DEM run (tools/generate/soft_sphere_dem.h), so velocities jump at
// collisions: the case for testing trackers and interpolation on collisional flow.
// docs/cases/rotating-drum.md gives the model.

#include <cstdint>
#include <memory>
#include <vector>

#include "tools/generate/dem_case.h"

namespace granary::generate {

class RotatingDrum final : public DemCase {
  public:
    /// Fills the drum and runs the warm-up (seconds of work for the default 5,000 spheres).
    explicit RotatingDrum(const CaseParameters& parameters);
    ~RotatingDrum() override;
    RotatingDrum(RotatingDrum&&) noexcept;
    RotatingDrum& operator=(RotatingDrum&&) noexcept;

    [[nodiscard]] std::string_view name() const override { return "rotating-drum"; }
    [[nodiscard]] std::string description() const override;
    /// The DEM state at t ≥ 0 (s after the warm-up); throws ValueError for t < 0. Calls for
    /// later times continue the cached run, an earlier t restarts from the warm-up state.
    [[nodiscard]] ParticleState particles(double t) const override;
    /// The drum wall (quad4) and the two end walls (tria3), turned by Ω t.
    [[nodiscard]] std::vector<Surface> surfaces(double t) const override;
    [[nodiscard]] bool surfaces_move() const override { return true; }
    [[nodiscard]] double default_dt() const override { return 0.01; }

    /// Drum radius R (m).
    [[nodiscard]] double drum_radius() const;
    /// Drum length L along y (m).
    [[nodiscard]] double drum_length() const;
    /// Ω (rad/s) about +y.
    [[nodiscard]] double angular_velocity() const;
    /// The DEM time step (s).
    [[nodiscard]] double dem_step() const;
    /// Duration of the shortest contact, two of the smallest spheres (s).
    [[nodiscard]] double contact_duration() const;
    /// Simulated time before t = 0 (s).
    [[nodiscard]] double warm_up_time() const;
    /// Angle (rad) of the bed's centre of mass from straight below the axis, at t = 0.
    [[nodiscard]] double bed_angle() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace granary::generate
