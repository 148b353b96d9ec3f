#pragma once
// A generated run written with run_writer and read back with the EnSight reader, for the cases
// whose tests compare the files, not the model, against their formulas.

#include <glm/vec3.hpp>

#include <cstdint>
#include <filesystem>
#include <vector>

#include "formats/ensight/ensight_data.h"
#include "tools/generate/dem_case.h"

namespace granary::generate::testing {

/// One step as the files hold it: particles in file order, values widened from float.
struct WrittenStep {
    double time = 0.0;
    std::vector<std::int32_t> id;
    std::vector<glm::dvec3> position;
    std::vector<glm::dvec3> velocity;
    std::vector<glm::dvec3> angular_velocity;
    std::vector<double> radius;
    std::vector<double> material;
};

/// Writes `steps` steps of `c` (particles shuffled every step) into a fresh `dir` with `write`,
/// then reads every step back through ensight::EnsightRun.
std::vector<WrittenStep> write_and_read(const DemCase& c, const std::filesystem::path& dir,
                                        int steps, const ensight::WriteOptions& write);

}  // namespace granary::generate::testing
