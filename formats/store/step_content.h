#pragma once
// What one step holds, as the converter gives it to the store writer and the reader gives it
// back: particles as columns, parts (boundary surfaces, fluid meshes) with their variables.

#include <cstdint>
#include <string>
#include <vector>

namespace granary::store {

/// One step's particles: one row per particle, in any order; IDs unique within the step.
struct ParticleStep {
    double time = 0.0;
    std::vector<std::uint64_t> ids;
    /// Interleaved x y z.
    std::vector<float> position;
    /// One per manifest attribute after "position": components values per particle.
    std::vector<std::vector<float>> attributes;

    [[nodiscard]] std::size_t count() const { return ids.size(); }
};

/// One element block of a part: EnSight element type name and 0-based connectivity; for
/// nsided, `counts` holds nodes per element; for nfaced, `counts` faces per element and
/// `face_counts` nodes per face.
struct PartElements {
    std::string type;
    std::uint64_t count = 0;  ///< elements in the block
    std::vector<std::int32_t> connectivity;
    std::vector<std::int32_t> counts;
    std::vector<std::int32_t> face_counts;

    friend bool operator==(const PartElements&, const PartElements&) = default;
};

struct PartStep {
    int number = 0;
    std::string name;
    /// Interleaved x y z per node.
    std::vector<float> xyz;
    std::vector<PartElements> elements;
    /// One per manifest part variable: components values per node or per element of the
    /// part (element variables in block order); empty when the part does not have it.
    std::vector<std::vector<float>> values;
};

struct StepContent {
    ParticleStep particles;
    std::vector<PartStep> parts;
};

}  // namespace granary::store
