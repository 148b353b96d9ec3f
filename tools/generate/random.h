#pragma once
// Deterministic random numbers for the generated cases. std::mt19937_64 gives the same raw
// sequence everywhere, but the standard distributions do not, so the mapping to [0, 1) is ours.

#include <cstdint>
#include <random>

namespace granary::generate {

/// A seeded stream of uniform numbers that is identical on every platform.
class Random {
  public:
    explicit Random(std::uint64_t seed) : engine_(seed) {}
    /// Uniform in [0, 1).
    double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
    /// Uniform in [lo, hi).
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    /// Uniform integer in [0, n).
    std::uint64_t below(std::uint64_t n) {
        return static_cast<std::uint64_t>(uniform() * static_cast<double>(n));
    }

  private:
    std::mt19937_64 engine_;
};

/// Mixes a seed with a stream number so that independent streams do not overlap.
inline std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t stream) {
    std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

}  // namespace granary::generate
