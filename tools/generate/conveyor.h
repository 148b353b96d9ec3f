#pragma once
// `conveyor`: a belt-conveyor transfer station. Polydisperse rocks leave a hopper, fall on an
// upper belt, are thrown off its head pulley into a transfer chute with two curved plates (a
// hood that turns the stream 90° and a spoon that brakes its fall) and land on a lower belt at
// 90°, which carries them out of the domain. Particles are born and die, so the count changes
// from step to step. docs/generate.md gives the model.

#include "tools/generate/dem_case.h"

namespace granary::generate {

class Conveyor final : public DemCase {
public:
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

private:
    struct Impl;
    std::shared_ptr<const Impl> impl_;
};

}  // namespace granary::generate
