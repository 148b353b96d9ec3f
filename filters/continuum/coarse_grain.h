#pragma once
// Coarse-graining of DEM particles onto sparse voxel grids (MercuryCG's definitions, Weinhart et
// al. 2012): a Gaussian kernel φ of standard deviation W cut off at C·W and normalised over that
// ball, fields evaluated at voxel centres as sums over the particles within the cut-off.
// docs/continuum.md gives the definitions; this file is plain C++ (no OpenVDB): it fills
// grid::VoxelGrid leaves, which formats/vdb/vdb_file.h writes.

#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "formats/vdb/voxel_grid.h"

namespace granary::continuum {

/// The kernel: φ(r) = exp(−r²/2W²) / Z for r < C·W, else 0, with
/// Z = (2πW²)^{3/2} [erf(C/√2) − √(2/π) C e^{−C²/2}] so that its integral over the ball is 1.
struct GaussianKernel {
    double width = 0.0;   ///< W, standard deviation (m)
    double cutoff = 3.0;  ///< C, in widths
    [[nodiscard]] double reach() const { return cutoff * width; }
    [[nodiscard]] double normalisation() const;  ///< Z
    [[nodiscard]] double operator()(double r_squared) const;
};

/// Every field `granary grid` can compute (docs/continuum.md).
enum class Field {
    number_density,
    density,
    solid_fraction,
    momentum,
    velocity,
    granular_temperature,
    kinetic_stress,  ///< six grids kinetic_stress_xx … _yz
    kinetic_pressure,
    angular_velocity,  ///< mass-weighted mean angular velocity
    mean_attribute,    ///< mass-weighted mean of an attribute ("mean:ATTR")
};

struct FieldRequest {
    Field field = Field::solid_fraction;
    std::string attribute;  ///< for mean_attribute
};

/// Parses "solid_fraction,velocity,mean:type" into requests; throws ValueError naming a bad
/// entry and listing the valid ones.
std::vector<FieldRequest> parse_fields(const std::string& list);

/// The particles of one step as the coarse-graining reads them: centres, radii, masses and
/// what the requested fields need. Spans are the caller's and must outlive the call.
struct CgParticles {
    std::span<const float> position;          ///< x y z per particle
    std::span<const float> radius;            ///< per particle
    std::span<const float> mass;              ///< per particle
    std::span<const float> velocity;          ///< x y z per particle, or empty
    std::span<const float> angular_velocity;  ///< x y z per particle, or empty
    struct Attribute {
        std::string name;
        int components = 1;
        std::span<const float> values;
    };
    std::vector<Attribute> attributes;  ///< for mean:ATTR, by name
    /// > 0 when every mass is this density (kg/m³) times the sphere's volume (a store without
    /// masses): Σ V φ is then Σ m φ over it, and the sums need one channel fewer.
    double grain_density = 0.0;
    [[nodiscard]] std::size_t count() const { return radius.size(); }
};

struct CoarseGrainSettings {
    double voxel_size = 0.0;  ///< H: voxel (i, j, k) has its centre at (i, j, k) × H
    GaussianKernel kernel;
    /// Renormalise each particle's weights over the voxel centres it reaches so that the
    /// discrete sums conserve mass exactly (default: the continuous normalisation).
    bool conserve = false;
    /// Only voxel centres inside this box (min x y z, max x y z) are computed.
    std::optional<std::array<double, 6>> box;
};

/// The grids of `fields` for `particles`, sharing one topology: active exactly at the voxel
/// centres within the cut-off of some particle (inside the box when given). Parallel over
/// leaves; memory ∝ active voxels. Throws ValueError when a field needs an attribute the
/// particles lack (velocity for momentum, …), naming it.
std::vector<grid::VoxelGrid> coarse_grain(const CgParticles& particles,
                                          const std::vector<FieldRequest>& fields,
                                          const CoarseGrainSettings& settings);

/// The names of the grids `fields` produce, in the order coarse_grain returns them.
std::vector<std::string> grid_names(const std::vector<FieldRequest>& fields);

}  // namespace granary::continuum
