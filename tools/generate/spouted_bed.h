#pragma once
// `spouted-bed`: a pseudo-2D spouted bed, 152 mm wide with a 19 mm nozzle at the bottom of a
// 45° hopper. Particles rise in a central spout, fly up in a fountain, land on the annular bed
// and move slowly down towards the spout. A fluid part (hexa8 cells filling the chamber)
// carries a per-node gas velocity field, as a coupled CFD–DEM run would write.
// docs/cases/spouted-bed.md gives the model.

#include <cstdint>
#include <memory>
#include <vector>

#include "tools/generate/dem_case.h"

namespace granary::generate {

class SpoutedBed final : public DemCase {
  public:
    /// Where a particle is on its loop.
    enum class Stage : std::uint8_t { annulus, entrainment, spout, fountain };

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

    /// The gas streamfunction ψ (m²/s) at p and t: u_x = −∂ψ/∂z, u_z = ∂ψ/∂x.
    [[nodiscard]] double gas_streamfunction(const glm::dvec3& p, double t) const;
    /// The loop stage of every particle at time t, in the order of particles(t).
    [[nodiscard]] std::vector<Stage> stages(double t) const;
    /// The loop period (s): every particle is back where it was after this time.
    [[nodiscard]] double period() const;
    /// Height of the bed surface (m), where the fountain lands and the spout ends.
    [[nodiscard]] double bed_height() const;
    /// Height (m) at which annulus particles leave for the spout.
    [[nodiscard]] double bed_bottom() const;
    /// Rise speed in the spout (m/s).
    [[nodiscard]] double spout_speed() const;
    /// Descent speed in the annulus (m/s).
    [[nodiscard]] double annulus_speed() const;

  private:
    struct Impl;
    std::shared_ptr<const Impl> impl_;
};

}  // namespace granary::generate
