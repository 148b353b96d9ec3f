#pragma once
// Candidate contact pairs for the soft-sphere DEM (tools/generate/soft_sphere_dem.h): a Verlet
// list built through a cell list. Each pair carries the tangential spring of its contact, so a
// rebuild must hand the springs of pairs that survive over to the new list.

#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

namespace granary::generate::dem {

/// A candidate pair i < j and the tangential spring of its contact (m; zero while apart).
struct Pair {
    std::int32_t i = 0;
    std::int32_t j = 0;
    glm::dvec3 spring{0.0};
    /// √ of the pair's effective mass, filled in by the force loop on first use (0: not yet).
    double root_mass = 0.0;
};

/// The box the cell grid covers; centres outside it fall into the edge cells.
struct Box {
    glm::dvec3 lo{0.0};
    glm::dvec3 hi{0.0};
};

/// The pairs whose surfaces are closer than `skin`, sorted by (i, j), with the springs of the
/// pairs of `old` (sorted the same way) carried over.
std::vector<Pair> build_pairs(const std::vector<glm::dvec3>& position,
                              const std::vector<double>& radius, double skin, const Box& box,
                              const std::vector<Pair>& old);

}  // namespace granary::generate::dem
