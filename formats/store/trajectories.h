#pragma once
// What a trajectory read gives back: chosen particles over consecutive steps, particle-major.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace granary::store {

/// Values of chosen particles at consecutive steps, particle-major: entry (p, s) is particle p
/// at step first_step + s.
struct Trajectories {
    std::vector<std::uint64_t> ids;  ///< ascending
    std::size_t first_step = 0;
    std::size_t steps = 0;
    std::vector<std::string> attribute_names;    ///< the attributes after position
    std::vector<std::uint8_t> present;           ///< ids × steps
    std::vector<float> position;                 ///< ids × steps × 3
    std::vector<std::vector<float>> attributes;  ///< per attribute: ids × steps × components
    std::vector<int> components;

    [[nodiscard]] std::size_t at(std::size_t particle, std::size_t step) const {
        return particle * steps + step;
    }
};

}  // namespace granary::store
