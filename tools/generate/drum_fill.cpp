#include "tools/generate/drum_fill.h"

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "tools/generate/random.h"

namespace granary::generate::drum {
namespace {

constexpr double kStartTilt = 30.0 * std::numbers::pi / 180.0;
constexpr double kGap = 1.02;  // site spacing over the closest allowed centre distance

struct Site {
    glm::dvec3 centre;
    bool exclusive;  // on the sublattice that alone may hold the largest spheres
};

// Sites of a face-centred cubic lattice with nearest neighbours `spacing` apart, at least
// `inset` inside the drum, in a fixed order. Nearest neighbours always sit on
// different ones of the lattice's four simple cubic sublattices, so spheres that may not be
// neighbours can share one.
std::vector<Site> fcc_sites(double spacing, double inset, double radius, double length) {
    const double a = spacing * std::numbers::sqrt2;  // the cubic cell
    const double reach = radius - inset;
    const std::array<glm::dvec3, 4> basis{
        {{0.0, 0.0, 0.0}, {0.5, 0.5, 0.0}, {0.5, 0.0, 0.5}, {0.0, 0.5, 0.5}}};
    const int across = static_cast<int>(std::ceil(radius / a)) + 1;
    const int along = static_cast<int>(std::ceil(length / a)) + 1;
    std::vector<Site> sites;
    for (int k = -across; k <= across; ++k) {
        for (int j = 0; j <= along; ++j) {
            for (int i = -across; i <= across; ++i) {
                for (std::size_t b = 0; b < basis.size(); ++b) {
                    const glm::dvec3 p = a * (glm::dvec3{i, j, k} + basis[b]);
                    const bool inside =
                        std::hypot(p.x, p.z) <= reach && p.y >= inset && p.y <= length - inset;
                    if (inside) {
                        sites.push_back({p, b == 0});
                    }
                }
            }
        }
    }
    return sites;
}

// Lowest under a plane rising towards −x at the bed's angle, so that the bed starts roughly
// where the turning wall will hold it; ties keep the fixed generation order.
void sort_by_height(std::vector<Site>& sites) {
    const double c = std::cos(kStartTilt);
    const double s = std::sin(kStartTilt);
    std::stable_sort(sites.begin(), sites.end(), [c, s](const Site& a, const Site& b) {
        return a.centre.z * c + a.centre.x * s < b.centre.z * c + b.centre.x * s;
    });
}

}  // namespace

Bed draw_bed(std::int64_t n, std::uint64_t seed) {
    Bed bed;
    bed.radius.reserve(static_cast<std::size_t>(n));
    std::int64_t placed = 0;
    for (std::size_t c = 0; c < kSizes.size(); ++c) {
        const bool last = c + 1 == kSizes.size();
        const auto count =
            last ? n - placed
                 : std::min(n - placed, static_cast<std::int64_t>(std::llround(
                                            kSizes[c].share * static_cast<double>(n))));
        for (std::int64_t k = 0; k < count; ++k) {
            bed.radius.push_back(kSizes[c].radius);
            bed.material.push_back(kSizes[c].material);
        }
        placed += count;
    }
    // Fisher–Yates on both arrays together, so that sizes are mixed through the ids.
    Random random(mix_seed(seed, 11));
    for (std::size_t i = bed.radius.size(); i > 1; --i) {
        const std::size_t j = random.below(i);
        std::swap(bed.radius[i - 1], bed.radius[j]);
        std::swap(bed.material[i - 1], bed.material[j]);
    }
    return bed;
}

double solid_volume(const Bed& bed) {
    double v = 0.0;
    for (const double r : bed.radius) {
        v += 4.0 / 3.0 * std::numbers::pi * r * r * r;
    }
    return v;
}

std::vector<glm::dvec3> lattice_fill(const Bed& bed, double radius, double length,
                                     std::uint64_t seed) {
    // Sites are spaced for the two largest sizes; only the exclusive sublattice takes the
    // largest, so no two of them are neighbours. That packs a third more sites than a
    // spacing of one largest diameter.
    const double largest = kSizes[3].radius;
    const double spacing = kGap * (largest + kSizes[2].radius);
    auto sites = fcc_sites(spacing, largest, radius, length);
    sort_by_height(sites);
    std::vector<std::size_t> big, rest;
    for (std::size_t i = 0; i < bed.radius.size(); ++i) {
        (bed.radius[i] > kSizes[2].radius ? big : rest).push_back(i);
    }
    std::vector<glm::dvec3> centres(bed.radius.size());
    Random random(mix_seed(seed, 12));
    std::size_t next_big = 0;
    std::size_t next_rest = 0;
    for (const auto& site : sites) {
        std::size_t i = 0;
        if (site.exclusive && next_big < big.size()) {
            i = big[next_big++];
        } else if (next_rest < rest.size()) {
            i = rest[next_rest++];
        } else {
            continue;
        }
        // Moves of up to s − r_max − r_i keep any two neighbours apart (no two largest
        // spheres are neighbours, and s < 2 r_max) and every sphere inside the wall.
        const double freedom = std::max(spacing - largest - bed.radius[i], 0.0);
        const glm::dvec3 offset{random.uniform(-1.0, 1.0), random.uniform(-1.0, 1.0),
                                random.uniform(-1.0, 1.0)};
        centres[i] = site.centre + freedom / std::sqrt(3.0) * offset;
        if (next_big == big.size() && next_rest == rest.size()) {
            return centres;
        }
    }
    throw ValueError(
        fmt::format("rotating-drum: the drum holds too few starting sites ({}) for "
                    "{} spheres",
                    sites.size(), bed.radius.size()));
}

}  // namespace granary::generate::drum
