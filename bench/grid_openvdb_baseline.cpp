#include "bench/grid_openvdb_baseline.h"

#include <openvdb/openvdb.h>
#include <openvdb/points/PointAttribute.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointDataGrid.h>
#include <openvdb/points/PointRasterizeTrilinear.h>
#include <openvdb/tools/PointIndexGrid.h>

#include <vector>

namespace granary::bench {
namespace {

namespace vdb = openvdb;

std::vector<vdb::Vec3f> vec3s(const std::vector<float>& xyz) {
    std::vector<vdb::Vec3f> out(xyz.size() / 3);
    for (std::size_t i = 0; i < out.size(); ++i) {
        out[i] = vdb::Vec3f(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    }
    return out;
}

// The active values of a rasterised tree, summed (double), and how many there are.
template <typename TreeT>
std::pair<std::size_t, double> active_sum(const TreeT& tree) {
    double sum = 0.0;
    for (auto it = tree.cbeginValueOn(); it; ++it) {
        sum += static_cast<double>(*it);
    }
    return {static_cast<std::size_t>(tree.activeVoxelCount()), sum};
}

}  // namespace

OpenVdbTrilinearRun openvdb_trilinear(const BaselineParticles& particles, double voxel) {
    vdb::initialize();
    // The conversions to OpenVDB's types are input, not part of either side's work.
    const std::vector<vdb::Vec3f> positions = vec3s(particles.position);
    const std::vector<vdb::Vec3f> velocities = vec3s(particles.velocity);
    const vdb::points::PointAttributeVector<vdb::Vec3f> position_list(positions);
    const vdb::points::PointAttributeVector<float> mass_list(particles.mass);
    const vdb::points::PointAttributeVector<vdb::Vec3f> velocity_list(velocities);
    OpenVdbTrilinearRun run;

    Stopwatch watch;
    const auto transform = vdb::math::Transform::createLinearTransform(voxel);
    const auto index =
        vdb::tools::createPointIndexGrid<vdb::tools::PointIndexGrid>(position_list, *transform);
    auto points =
        vdb::points::createPointDataGrid<vdb::points::NullCodec, vdb::points::PointDataGrid>(
            *index, position_list, *transform);
    auto& tree = points->tree();
    vdb::points::appendAttribute<float>(tree, "mass");
    vdb::points::populateAttribute(tree, index->tree(), "mass", mass_list);
    vdb::points::appendAttribute<vdb::Vec3f>(tree, "v");
    vdb::points::populateAttribute(tree, index->tree(), "v", velocity_list);
    run.build = watch.elapsed();

    watch = Stopwatch{};
    const auto mass = vdb::points::rasterizeTrilinear</*Staggered=*/false, float>(tree, "mass");
    run.mass = watch.elapsed();
    watch = Stopwatch{};
    const auto velocity =
        vdb::points::rasterizeTrilinear</*Staggered=*/false, vdb::Vec3f>(tree, "v");
    run.velocity = watch.elapsed();
    std::tie(run.mass_voxels, run.mass_sum) = active_sum(*mass);
    if (velocity->activeVoxelCount() != mass->activeVoxelCount()) {
        run.mass_voxels = 0;  // the two splats of the same points must share their voxels
    }
    return run;
}

}  // namespace granary::bench
