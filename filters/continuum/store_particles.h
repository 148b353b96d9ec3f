#pragma once
// One store step as the coarse-graining reads it: the attributes the requested fields need,
// radii (a radius attribute or half a diameter), masses (a mass attribute, else the particle
// density times the sphere volume), found by the names solvers and exporters use.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "filters/continuum/coarse_grain.h"
#include "formats/store/store_reader.h"

namespace granary::continuum {

/// A loaded step: owns the arrays that `particles` views. Reused across steps.
struct CgStep {
    store::ParticleStep step;
    std::vector<float> radius;
    std::vector<float> mass;
    CgParticles particles;
    bool mass_from_density = false;  ///< no mass attribute: ρₚ × 4/3 π r³
};

struct CgReadOptions {
    /// Grain density (kg/m³) for stores without a mass attribute.
    double particle_density = 2500.0;
    /// Read only the particles within this box (min x y z, max x y z), already grown by the
    /// kernel's reach by the caller.
    std::optional<store::Box> box;
};

/// Loads `step` of `store` into `out` with what `fields` need. Throws ValueError when the
/// store has no radius or diameter, or lacks an attribute a field needs (naming it).
void load_cg_step(const store::Store& store, std::size_t step,
                  const std::vector<FieldRequest>& fields, const CgReadOptions& options,
                  CgStep& out);

/// The median particle diameter at `step` (for the default kernel width).
double median_diameter(const store::Store& store, std::size_t step);

}  // namespace granary::continuum
