#pragma once
// Dense random packings of polydisperse spheres for the kinematic cases (`rigid-rotation`,
// `simple-shear`): random centres inside a region, pushed apart until no two spheres overlap by
// more than a tolerance. The spheres grow from a fraction of their size while they are pushed,
// so the packing is random (no lattice) and reaches fill fractions near 0.55.

#include <glm/vec3.hpp>

#include <cstdint>
#include <functional>
#include <vector>

namespace granary::generate::packing {

/// Where sphere centres may lie. The centres' region depends on the radius (a sphere keeps
/// its radius inside the walls).
struct Region {
    /// A box that holds every allowed centre; it sizes the cell grid and the first draws.
    glm::dvec3 lo{0.0};
    glm::dvec3 hi{0.0};
    /// When true, x is periodic over [lo.x, hi.x): distances use the nearest image.
    bool periodic_x = false;
    /// Whether a sphere of radius r centred at p is allowed.
    std::function<bool(const glm::dvec3& p, double r)> contains;
    /// The allowed centre nearest to p for radius r (x need not be wrapped).
    std::function<glm::dvec3(const glm::dvec3& p, double r)> confine;
};

/// A packing: centres, radii and a material per sphere (1 for the smaller half of the radius
/// range, 2 for the larger), in drawing order.
struct Packing {
    std::vector<glm::dvec3> centre;
    std::vector<double> radius;
    std::vector<std::int32_t> material;
    /// Largest (r_i + r_j − |c_i − c_j|) / (r_i + r_j) left over all pairs.
    double max_relative_overlap = 0.0;
};

/// What to pack.
struct Request {
    std::int64_t count = 0;
    double radius_min = 0.0;  ///< radii uniform in [radius_min, radius_max] by number
    double radius_max = 0.0;
    std::uint64_t seed = 1;
    /// Stop once no pair overlaps by more than this fraction of its radius sum.
    double tolerance = 1e-4;
};

/// Packs `request.count` spheres into `region`; deterministic for a seed, whatever the thread
/// count. Throws ValueError when the spheres cannot be separated to the tolerance (too many
/// for the region).
Packing pack(const Region& region, const Request& request);

/// Total volume of the spheres (m³).
double solid_volume(const Packing& packing);

}  // namespace granary::generate::packing
