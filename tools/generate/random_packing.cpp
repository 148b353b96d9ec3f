#include "tools/generate/random_packing.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "tools/generate/random.h"

namespace granary::generate::packing {
namespace {

// The spheres start at this fraction of their radius and reach full size after kGrowSteps
// sweeps: random centres at full size would overlap so deeply that pushing them apart leaves
// holes and clusters.
constexpr double kStartScale = 0.5;
constexpr int kGrowSteps = 40;
constexpr int kMaxSweeps = 4000;
// Pairs are pushed apart to this relative gap, so that they end clear of each other instead of
// approaching contact geometrically, one sweep after another.
constexpr double kGap = 1e-3;
constexpr int kDrawAttempts = 10'000;

// A uniform grid of cells at least one largest diameter wide, rebuilt every sweep: a sphere
// overlaps only spheres in its own and the 26 surrounding cells.
class CellGrid {
  public:
    CellGrid(const Region& region, double cell) : lo_(region.lo), periodic_(region.periodic_x) {
        const glm::dvec3 extent = region.hi - region.lo;
        for (int a = 0; a < 3; ++a) {
            n_[a] = std::max(1, static_cast<int>(std::floor(extent[a] / cell)));
            size_[a] = std::max(extent[a] / n_[a], 1e-300);
        }
        start_.resize(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2] + 1);
    }

    void fill(const std::vector<glm::dvec3>& centre) {
        cell_of_.resize(centre.size());
        std::fill(start_.begin(), start_.end(), 0u);
        for (std::size_t i = 0; i < centre.size(); ++i) {
            cell_of_[i] = flat(coordinates(centre[i]));
            ++start_[cell_of_[i] + 1];
        }
        for (std::size_t c = 1; c < start_.size(); ++c) {
            start_[c] += start_[c - 1];
        }
        members_.resize(centre.size());
        std::vector<std::uint32_t> next(start_.begin(), start_.end() - 1);
        for (std::size_t i = 0; i < centre.size(); ++i) {
            members_[next[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
        }
    }

    // Calls visit(j) for every sphere in the cells around sphere i, in a fixed order.
    template <typename Visit>
    void for_neighbours(const glm::dvec3& p, Visit&& visit) const {
        const std::array<int, 3> c = coordinates(p);
        std::array<int, 3> lo{};
        std::array<int, 3> hi{};
        for (int a = 0; a < 3; ++a) {
            const bool wrap = a == 0 && periodic_ && n_[0] >= 3;
            lo[a] = wrap ? c[a] - 1 : std::max(0, c[a] - 1);
            hi[a] = wrap ? c[a] + 1 : std::min(n_[a] - 1, c[a] + 1);
        }
        for (int k = lo[2]; k <= hi[2]; ++k) {
            for (int j = lo[1]; j <= hi[1]; ++j) {
                for (int i = lo[0]; i <= hi[0]; ++i) {
                    const std::size_t cell = flat({(i + n_[0]) % n_[0], j, k});
                    for (std::uint32_t m = start_[cell]; m < start_[cell + 1]; ++m) {
                        visit(members_[m]);
                    }
                }
            }
        }
    }

  private:
    [[nodiscard]] std::array<int, 3> coordinates(const glm::dvec3& p) const {
        std::array<int, 3> c{};
        for (int a = 0; a < 3; ++a) {
            const int raw = static_cast<int>(std::floor((p[a] - lo_[a]) / size_[a]));
            c[a] = std::clamp(raw, 0, n_[a] - 1);
        }
        return c;
    }
    [[nodiscard]] std::size_t flat(const std::array<int, 3>& c) const {
        return (static_cast<std::size_t>(c[2]) * n_[1] + c[1]) * n_[0] + c[0];
    }

    glm::dvec3 lo_;
    bool periodic_;
    std::array<int, 3> n_{};
    glm::dvec3 size_{1.0};
    std::vector<std::uint32_t> start_;
    std::vector<std::uint32_t> members_;
    std::vector<std::size_t> cell_of_;
};

double wrap(double x, double lo, double period) {
    const double u = std::fmod(x - lo, period);
    return lo + (u < 0.0 ? u + period : u);
}

// The vector from b to a, through the nearest periodic image when x is periodic.
glm::dvec3 separation(const glm::dvec3& a, const glm::dvec3& b, const Region& region) {
    glm::dvec3 d = a - b;
    if (region.periodic_x) {
        const double period = region.hi.x - region.lo.x;
        d.x -= period * std::round(d.x / period);
    }
    return d;
}

void check(const Region& region, const Request& request) {
    const bool box = glm::all(glm::lessThan(region.lo, region.hi));
    if (!box || !region.contains || !region.confine) {
        throw ValueError("packing: the region needs a box with lo < hi and both tests");
    }
    if (request.count < 0 || !(request.radius_min > 0.0) ||
        !(request.radius_max >= request.radius_min)) {
        throw ValueError(fmt::format("packing: bad request ({} spheres, radii {} to {} m)",
                                     request.count, request.radius_min, request.radius_max));
    }
}

// Radii uniform by number, then centres uniform over the region's allowed centres.
Packing draw(const Region& region, const Request& request) {
    Random random(mix_seed(request.seed, 0x7061636b));
    Packing p;
    const auto n = static_cast<std::size_t>(request.count);
    const double middle = 0.5 * (request.radius_min + request.radius_max);
    for (std::size_t i = 0; i < n; ++i) {
        p.radius.push_back(random.uniform(request.radius_min, request.radius_max));
        p.material.push_back(p.radius.back() < middle ? 1 : 2);
    }
    for (std::size_t i = 0; i < n; ++i) {
        for (int attempt = 0;; ++attempt) {
            const glm::dvec3 c{random.uniform(region.lo.x, region.hi.x),
                               random.uniform(region.lo.y, region.hi.y),
                               random.uniform(region.lo.z, region.hi.z)};
            if (region.contains(c, p.radius[i])) {
                p.centre.push_back(c);
                break;
            }
            if (attempt == kDrawAttempts) {
                throw ValueError("packing: the region leaves no room for a sphere's centre");
            }
        }
    }
    return p;
}

// One Gauss–Seidel sweep at radius scale `scale`: each overlapping pair, in a fixed order, is
// moved apart at once, half the way each, to a gap of kGap (a sweep that only summed pushes
// converges several times slower in a dense bed). Returns the deepest relative overlap met.
double relax(Packing& p, const Region& region, const CellGrid& grid, double scale) {
    double worst = 0.0;
    for (std::size_t i = 0; i < p.centre.size(); ++i) {
        grid.for_neighbours(p.centre[i], [&](std::uint32_t j) {
            if (j <= i) {
                return;
            }
            const glm::dvec3 d = separation(p.centre[i], p.centre[j], region);
            const double reach = scale * (p.radius[i] + p.radius[j]);
            const double target = (1.0 + kGap) * reach;
            if (glm::dot(d, d) >= target * target) {
                return;
            }
            const double distance = glm::length(d);
            // Coincident centres part along a direction fixed by the pair's order.
            const glm::dvec3 away = distance > 0.0 ? d / distance : glm::dvec3{1.0, 0.0, 0.0};
            const glm::dvec3 move = 0.5 * (target - distance) * away;
            p.centre[i] += move;
            p.centre[j] -= move;
            worst = std::max(worst, (reach - distance) / reach);
        });
    }
    return worst;
}

// The deepest relative overlap of any pair, measured without moving anything.
double deepest_overlap(const Packing& p, const Region& region, const CellGrid& grid) {
    std::vector<double> deepest(p.centre.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, p.centre.size(), 256), [&](auto range) {
        for (std::size_t i = range.begin(); i != range.end(); ++i) {
            double worst = 0.0;
            grid.for_neighbours(p.centre[i], [&](std::uint32_t j) {
                const double reach = p.radius[i] + p.radius[j];
                const glm::dvec3 d = separation(p.centre[i], p.centre[j], region);
                if (j != i && glm::dot(d, d) < reach * reach) {
                    worst = std::max(worst, (reach - glm::length(d)) / reach);
                }
            });
            deepest[i] = worst;
        }
    });
    return deepest.empty() ? 0.0 : *std::max_element(deepest.begin(), deepest.end());
}

void confine_all(Packing& p, const Region& region, double scale) {
    const double period = region.hi.x - region.lo.x;
    for (std::size_t i = 0; i < p.centre.size(); ++i) {
        glm::dvec3 c = region.confine(p.centre[i], scale * p.radius[i]);
        if (region.periodic_x) {
            c.x = wrap(c.x, region.lo.x, period);
        }
        p.centre[i] = c;
    }
}

}  // namespace

Packing pack(const Region& region, const Request& request) {
    check(region, request);
    Packing p = draw(region, request);
    CellGrid grid(region, 2.0 * request.radius_max);
    for (int sweep = 0; sweep <= kMaxSweeps; ++sweep) {
        const double scale =
            std::min(1.0, kStartScale + (1.0 - kStartScale) * sweep / double{kGrowSteps});
        grid.fill(p.centre);
        const double met = relax(p, region, grid, scale);
        confine_all(p, region, scale);
        // The sweep moved spheres after measuring them, so a quiet sweep is confirmed by a
        // measurement of the positions as they are now.
        if (scale == 1.0 && met <= request.tolerance) {
            grid.fill(p.centre);
            p.max_relative_overlap = deepest_overlap(p, region, grid);
            if (p.max_relative_overlap <= request.tolerance) {
                return p;
            }
        }
    }
    grid.fill(p.centre);
    throw ValueError(fmt::format(
        "packing: {} spheres of {} to {} mm still overlap by {:.2g} of a radius sum after {} "
        "sweeps; the region is too full",
        request.count, 1e3 * request.radius_min, 1e3 * request.radius_max,
        deepest_overlap(p, region, grid), kMaxSweeps));
}

double solid_volume(const Packing& packing) {
    double v = 0.0;
    for (const double r : packing.radius) {
        v += 4.0 / 3.0 * std::numbers::pi * r * r * r;
    }
    return v;
}

}  // namespace granary::generate::packing
