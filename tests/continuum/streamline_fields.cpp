#include "tests/continuum/streamline_fields.h"

#include <cmath>
#include <map>

namespace granary::testing {

std::shared_ptr<const grid::LeafTopology> make_topology(
    double voxel_size, const grid::Coord& lo, const grid::Coord& hi,
    const std::function<bool(const Vec3&)>& active) {
    std::map<grid::Coord, grid::ActiveMask> leaves;  // ordered as LeafTopology wants
    for (std::int32_t i = lo[0]; i <= hi[0]; ++i) {
        for (std::int32_t j = lo[1]; j <= hi[1]; ++j) {
            for (std::int32_t k = lo[2]; k <= hi[2]; ++k) {
                if (active({i * voxel_size, j * voxel_size, k * voxel_size})) {
                    leaves[grid::leaf_origin(i, j, k)].set(grid::leaf_offset(i, j, k));
                }
            }
        }
    }
    std::vector<grid::Coord> origins;
    std::vector<grid::ActiveMask> masks;
    for (const auto& [origin, mask] : leaves) {
        origins.push_back(origin);
        masks.push_back(mask);
    }
    return std::make_shared<grid::LeafTopology>(voxel_size, std::move(origins), std::move(masks));
}

grid::VoxelGrid fill_grid(std::string name, std::shared_ptr<const grid::LeafTopology> topology,
                          int components, const std::function<Vec3(const Vec3&)>& value) {
    grid::VoxelGrid g;
    g.name = std::move(name);
    g.components = components;
    g.values.assign(topology->leaf_count() * grid::kLeafVoxels * components, 0.0f);
    const double h = topology->voxel_size();
    for (std::size_t n = 0; n < topology->leaf_count(); ++n) {
        const auto& o = topology->origins()[n];
        for (int v = 0; v < grid::kLeafVoxels; ++v) {
            if (!topology->masks()[n].test(v)) {
                continue;
            }
            const Vec3 centre{(o[0] + (v >> 6)) * h, (o[1] + ((v >> 3) & 7)) * h,
                              (o[2] + (v & 7)) * h};
            const Vec3 x = value(centre);
            for (int c = 0; c < components; ++c) {
                g.values[(n * grid::kLeafVoxels + v) * components + c] = static_cast<float>(x[c]);
            }
        }
    }
    g.topology = std::move(topology);
    g.validate();
    return g;
}

double RotationField::radius(const Vec3& p) const {
    return std::hypot(p[0] - cx, p[1] - cy);
}

grid::VoxelGrid RotationField::grid(const std::string& name) const {
    const auto n = static_cast<std::int32_t>(std::ceil((r_out + 1.0) / voxel_size));
    const auto nz = static_cast<std::int32_t>(std::ceil(half_height / voxel_size));
    auto topology = make_topology(voxel_size, {-n, -n, -nz}, {n, n, nz}, [this](const Vec3& p) {
        const double r = radius(p);
        return r >= r_in && r <= r_out && std::abs(p[2]) <= half_height;
    });
    return fill_grid(name, std::move(topology), 3, [this](const Vec3& p) { return velocity(p); });
}

}  // namespace granary::testing
