#pragma once
// The starting bed of the `rotating-drum` case: polydisperse radii drawn by number fraction and
// loose lattice positions inside the drum, from which the warm-up lets the bed fall and settle.

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace granary::generate::drum {

/// One size of the bed: radius, share by number, material type.
struct SizeClass {
    double radius;  ///< m
    double share;
    std::int32_t material;
};

/// The four sizes: 1.0 / 1.3 / 1.7 / 2.0 mm by number 30 / 30 / 25 / 15 %; the two small ones
/// are material 1, the two large ones material 2.
inline constexpr std::array<SizeClass, 4> kSizes{{
    {0.0010, 0.30, 1},
    {0.0013, 0.30, 1},
    {0.0017, 0.25, 2},
    {0.0020, 0.15, 2},
}};

/// Radii and materials of a bed, in id order.
struct Bed {
    std::vector<double> radius;
    std::vector<std::int32_t> material;
};

/// n spheres with exactly round(share · n) of each size (the remainder to the first sizes), in
/// an order shuffled by `seed`.
Bed draw_bed(std::int64_t n, std::uint64_t seed);

/// Total volume of the spheres (m³).
double solid_volume(const Bed& bed);

/// Starting centres: face-centred cubic sites 1.02 (2.0 + 1.7 mm) apart inside the drum (radius
/// R about the y axis, y in [0, L]), taken lowest first under a 30° plane, the largest spheres
/// only on one sublattice so that no two of them are neighbours; each sphere is moved at random
/// within the room its site leaves, so that the lattice leaves little trace once the bed has
/// fallen. Throws ValueError when the drum has too few sites.
std::vector<glm::dvec3> lattice_fill(const Bed& bed, double radius, double length,
                                     std::uint64_t seed);

}  // namespace granary::generate::drum
