#include "filters/continuum/time_average.h"

#include <fmt/format.h>

#include <algorithm>
#include <limits>

#include "core/error.h"

namespace granary::continuum {
namespace {

bool is_intensive(Field f) {
    return f == Field::velocity || f == Field::granular_temperature ||
           f == Field::angular_velocity || f == Field::mean_attribute;
}

}  // namespace

TimeAverage::TimeAverage(const std::vector<FieldRequest>& fields, double voxel_size)
    : names_(grid_names(fields)), voxel_size_(voxel_size) {
    for (const auto& f : fields) {
        const int grids = f.field == Field::kinetic_stress ? 6 : 1;
        const bool vector = f.field == Field::momentum || f.field == Field::velocity ||
                            f.field == Field::angular_velocity;
        for (int g = 0; g < grids; ++g) {
            components_.push_back(vector ? 3 : 1);  // mean:ATTR: corrected on the first add
            intensive_.push_back(is_intensive(f.field));
        }
    }
}

TimeAverage::TimeAverage(std::vector<std::string> names, bool intensive, double voxel_size)
    : names_(std::move(names)),
      components_(names_.size(), 1),
      intensive_(names_.size(), intensive),
      voxel_size_(voxel_size) {}

TimeAverage::Leaf& TimeAverage::leaf_at(const grid::Coord& origin) {
    auto [it, inserted] = leaves_.try_emplace(origin);
    if (inserted) {
        it->second.active_steps.assign(grid::kLeafVoxels, 0);
        for (const int c : components_) {
            it->second.sums.emplace_back(static_cast<std::size_t>(grid::kLeafVoxels * c), 0.0);
        }
    }
    return it->second;
}

void TimeAverage::add(const std::vector<grid::VoxelGrid>& step) {
    if (step.size() != names_.size()) {
        throw ValueError(
            fmt::format("time average of {} grids given {}", names_.size(), step.size()));
    }
    if (steps_ == std::numeric_limits<std::uint16_t>::max()) {
        throw ValueError("a time window holds at most 65535 steps");
    }
    if (steps_ == 0) {
        for (std::size_t g = 0; g < step.size(); ++g) {
            components_[g] = step[g].components;
        }
        leaves_.clear();
    }
    const auto& topology = *step.front().topology;
    for (std::size_t n = 0; n < topology.leaf_count(); ++n) {
        Leaf& leaf = leaf_at(topology.origins()[n]);
        const auto& mask = topology.masks()[n];
        for (int o = 0; o < grid::kLeafVoxels; ++o) {
            if (!mask.test(o)) {
                continue;
            }
            leaf.mask.set(o);
            ++leaf.active_steps[o];
            for (std::size_t g = 0; g < step.size(); ++g) {
                const auto c = static_cast<std::size_t>(components_[g]);
                const float* v = &step[g].values[(n * grid::kLeafVoxels + o) * c];
                for (std::size_t k = 0; k < c; ++k) {
                    leaf.sums[g][o * c + k] += v[k];
                }
            }
        }
    }
    ++steps_;
}

std::vector<grid::VoxelGrid> TimeAverage::result() const {
    if (steps_ == 0) {
        throw ValueError("a time average of no steps");
    }
    std::vector<grid::Coord> origins;
    std::vector<grid::ActiveMask> masks;
    std::vector<grid::VoxelGrid> out;
    for (std::size_t g = 0; g < names_.size(); ++g) {
        out.push_back(
            {.name = names_[g], .components = components_[g], .topology = nullptr, .values = {}});
        out.back().values.resize(leaves_.size() * grid::kLeafVoxels * components_[g]);
    }
    std::size_t n = 0;
    for (const auto& [origin, leaf] : leaves_) {  // std::map: sorted as LeafTopology wants
        origins.push_back(origin);
        masks.push_back(leaf.mask);
        for (std::size_t g = 0; g < out.size(); ++g) {
            const auto c = static_cast<std::size_t>(components_[g]);
            for (std::size_t o = 0; o < grid::kLeafVoxels; ++o) {
                const double count = intensive_[g] ? std::max<double>(leaf.active_steps[o], 1)
                                                   : static_cast<double>(steps_);
                for (std::size_t k = 0; k < c; ++k) {
                    out[g].values[(n * grid::kLeafVoxels + o) * c + k] =
                        static_cast<float>(leaf.sums[g][o * c + k] / count);
                }
            }
        }
        ++n;
    }
    const auto topology =
        std::make_shared<grid::LeafTopology>(voxel_size_, std::move(origins), std::move(masks));
    for (auto& g : out) {
        g.topology = topology;
    }
    return out;
}

std::pair<std::size_t, std::size_t> window_around(std::size_t step, std::size_t width,
                                                  std::size_t count) {
    if (width == 0) {
        throw ValueError("--time-window must be at least 1");
    }
    width = std::min(width, count);
    const std::size_t before = (width - 1) / 2;
    std::size_t first = step >= before ? step - before : 0;
    first = std::min(first, count - width);
    return {first, first + width - 1};
}

}  // namespace granary::continuum
