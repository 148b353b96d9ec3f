#pragma once
// The grid benchmark's runs: uniform random spheres in a unit box (radii uniform in 2–3 mm,
// velocities normal with 0.1 m/s per component), moved between steps as random walks, written
// as Granary stores with store::StoreWriter and kept between benchmark runs.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace granary::bench {

/// A random-walk run: how many particles, steps, and the seed that makes them.
struct WalkRun {
    std::size_t particles = 0;
    std::size_t steps = 0;
    std::uint64_t seed = 1;
};

/// Writes the store of `run` at `path` unless the store there was written from the same run
/// (its generator string says so); returns whether it wrote it.
bool ensure_walk_store(const std::filesystem::path& path, const WalkRun& run);

/// One step of a store as the baselines take it: centres, masses (2500 kg/m³ spheres, as
/// `granary grid` assumes for a store without a mass attribute) and velocities.
struct BaselineParticles {
    std::vector<float> position;  ///< x y z per particle
    std::vector<float> mass;
    std::vector<float> velocity;  ///< x y z per particle
    [[nodiscard]] std::size_t count() const { return mass.size(); }
};

/// Reads `step` of the store at `path` (written by ensure_walk_store).
BaselineParticles read_baseline_particles(const std::filesystem::path& path, std::size_t step);

}  // namespace granary::bench
