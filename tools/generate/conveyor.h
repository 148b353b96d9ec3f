#pragma once
// `conveyor`: a belt-conveyor transfer station. Polydisperse rocks leave a hopper, fall on an
// upper belt, are thrown off its head pulley into a transfer chute with two curved plates (a
// hood that turns the stream 90° and a spoon that brakes its fall) and land on a lower belt at
// 90°, which carries them out of the domain. Particles are born and die, so the count changes
// from step to step. docs/cases/conveyor.md gives the model.

#include "tools/generate/dem_case.h"

namespace granary::generate {

class Conveyor final : public DemCase {
  public:
    /// Where the belts and the chute are (m, m/s); the upper belt runs along +x, the lower along
    /// +y.
    struct Layout {
        double belt_speed = 0.0;        ///< speed of both belts and of every particle's path
        double belt_width = 0.0;        ///< width of both belts
        double upper_belt_z = 0.0;      ///< height of the upper belt's carrying surface
        double head_pulley_x = 0.0;     ///< end of the upper belt; the stream leaves it here
        double upper_landing_x = 0.0;   ///< where the stream from the hopper lands on the belt
        double lower_belt_z = 0.0;      ///< height of the lower belt's carrying surface
        double lower_belt_x = 0.0;      ///< centre line of the lower belt
        double lower_landing_y = 0.0;   ///< beyond this y every particle rests on the lower belt
        double lower_belt_end_y = 0.0;  ///< particles leave the domain here
        double turn_x = 0.0;            ///< centre of the hood turn, x (where the turn starts)
        double turn_y = 0.0;            ///< centre of the hood turn, y
        double hood_radius = 0.0;       ///< radius of the hood plate about the turn centre
    };

    explicit Conveyor(const CaseParameters& parameters);

    [[nodiscard]] std::string_view name() const override { return "conveyor"; }
    [[nodiscard]] std::string description() const override;
    [[nodiscard]] ParticleState particles(double t) const override;
    [[nodiscard]] std::vector<Surface> surfaces(double t) const override;
    [[nodiscard]] bool surfaces_move() const override { return false; }
    [[nodiscard]] double default_dt() const override { return 0.01; }

    /// Number of particles born (leaving the hopper outlet) in the time interval (t0, t1].
    [[nodiscard]] std::int64_t born_between(double t0, double t1) const;
    /// Number of particles that leave the domain (end of the lower belt) in (t0, t1].
    [[nodiscard]] std::int64_t died_between(double t0, double t1) const;
    /// Mean number of particles in the domain at steady state.
    [[nodiscard]] double steady_state_count() const;

    /// The belts and the chute.
    [[nodiscard]] const Layout& layout() const;
    /// Probability that a slot of the moving bed holds a particle.
    [[nodiscard]] double occupancy() const;
    /// Mean count with every slot filled: the largest steady-state count this case can give.
    [[nodiscard]] double capacity() const;
    /// Latest time (s) a query may ask for: later rows would need ids of 10^8 or more.
    [[nodiscard]] double max_time() const;

  private:
    struct Impl;
    std::shared_ptr<const Impl> impl_;
};

}  // namespace granary::generate
