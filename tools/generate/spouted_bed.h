#pragma once
// `spouted-bed`: a pseudo-2D spouted bed, 152 mm wide with a 19 mm nozzle at the bottom of a
// 45° hopper. Particles rise in a central spout, fly up in a fountain, land on the annular bed
// and move slowly down towards the spout. A fluid part (hexa8 cells filling the chamber)
// carries a per-node gas velocity field, as a coupled CFD–DEM run would write.
// docs/generate.md gives the model.

#include "tools/generate/dem_case.h"

namespace granary::generate {

class SpoutedBed final : public DemCase {
public:
    explicit SpoutedBed(const CaseParameters& parameters);

    [[nodiscard]] std::string_view name() const override { return "spouted-bed"; }
    [[nodiscard]] std::string description() const override;
    [[nodiscard]] ParticleState particles(double t) const override;
    [[nodiscard]] std::vector<Surface> surfaces(double t) const override;
    [[nodiscard]] bool surfaces_move() const override { return false; }
    [[nodiscard]] std::vector<NodeVectorField> node_fields(
        double t, const std::vector<Surface>& surfaces) const override;
    [[nodiscard]] double default_dt() const override { return 0.005; }

    /// The analytic gas velocity (m/s) at point p and time t.
    [[nodiscard]] glm::dvec3 gas_velocity(const glm::dvec3& p, double t) const;
    /// Whether a sphere of radius r centred at p lies inside the chamber walls.
    [[nodiscard]] bool inside_chamber(const glm::dvec3& p, double r) const;

private:
    struct Impl;
    std::shared_ptr<const Impl> impl_;
};

}  // namespace granary::generate
