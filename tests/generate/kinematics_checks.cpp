#include "tests/generate/kinematics_checks.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace granary::generate::testing {

std::vector<double> central_difference_errors(const DemCase& c, double t, double h) {
    const auto before = c.particles(t - h);
    const auto now = c.particles(t);
    const auto after = c.particles(t + h);
    std::unordered_map<std::int32_t, std::size_t> index_before, index_after;
    for (std::size_t i = 0; i < before.size(); ++i) {
        index_before[before.id[i]] = i;
    }
    for (std::size_t i = 0; i < after.size(); ++i) {
        index_after[after.id[i]] = i;
    }
    std::vector<double> errors;
    errors.reserve(now.size());
    for (std::size_t i = 0; i < now.size(); ++i) {
        const auto b = index_before.find(now.id[i]);
        const auto a = index_after.find(now.id[i]);
        if (b == index_before.end() || a == index_after.end()) {
            continue;
        }
        const glm::dvec3 fd = (after.position[a->second] - before.position[b->second]) / (2.0 * h);
        errors.push_back(glm::length(fd - now.velocity[i]));
    }
    return errors;
}

double quantile(std::vector<double> values, double q) {
    if (values.empty()) {
        return 0.0;
    }
    const auto k = static_cast<std::size_t>(q * static_cast<double>(values.size() - 1));
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
    return values[k];
}

OverlapSummary overlaps(const ParticleState& s) {
    OverlapSummary out;
    if (s.size() < 2) {
        return out;
    }
    const double cell = 2.0 * *std::max_element(s.radius.begin(), s.radius.end());
    auto key = [cell](const glm::dvec3& p, int dx, int dy, int dz) {
        const auto ix = static_cast<std::int64_t>(std::floor(p.x / cell)) + dx;
        const auto iy = static_cast<std::int64_t>(std::floor(p.y / cell)) + dy;
        const auto iz = static_cast<std::int64_t>(std::floor(p.z / cell)) + dz;
        // Exact packing (21 bits per axis), so distinct cells never share a key.
        constexpr std::int64_t kBias = 1 << 20;
        return ((ix + kBias) << 42) | ((iy + kBias) << 21) | (iz + kBias);
    };
    std::unordered_multimap<std::int64_t, std::size_t> grid;
    grid.reserve(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
        grid.emplace(key(s.position[i], 0, 0, 0), i);
    }
    for (std::size_t i = 0; i < s.size(); ++i) {
        for (int dx = -1; dx <= 1; ++dx) {
            for (int dy = -1; dy <= 1; ++dy) {
                for (int dz = -1; dz <= 1; ++dz) {
                    const auto range = grid.equal_range(key(s.position[i], dx, dy, dz));
                    for (auto it = range.first; it != range.second; ++it) {
                        const std::size_t j = it->second;
                        if (j <= i) {
                            continue;
                        }
                        const double sum = s.radius[i] + s.radius[j];
                        const double d = glm::length(s.position[i] - s.position[j]);
                        if (d < sum) {
                            ++out.overlapping_pairs;
                            out.max_relative_overlap =
                                std::max(out.max_relative_overlap, (sum - d) / sum);
                        }
                    }
                }
            }
        }
    }
    return out;
}

}  // namespace granary::generate::testing
