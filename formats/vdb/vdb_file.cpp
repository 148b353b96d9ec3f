// The one translation unit that reads and writes .vdb files: VoxelGrid leaves map one to one
// onto OpenVDB leaf nodes (same 8³ layout and offsets), so conversion is a copy per leaf.
#include "formats/vdb/vdb_file.h"

#include <fmt/format.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numeric>
#include <set>

#include "core/error.h"
#include "core/staged_file.h"

namespace granary::grid {
namespace {

void initialise_openvdb() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

openvdb::Coord to_vdb(const Coord& c) {
    return {c[0], c[1], c[2]};
}

template <typename GridT, typename Value>
typename GridT::Ptr make_vdb_grid(const VoxelGrid& grid, Value (*value_at)(const float*)) {
    auto out = GridT::create(Value(0.0f));
    out->setName(grid.name);
    out->setTransform(openvdb::math::Transform::createLinearTransform(grid.voxel_size()));
    auto& tree = out->tree();
    const auto& topology = *grid.topology;
    const auto stride = static_cast<std::size_t>(grid.components);
    for (std::size_t n = 0; n < topology.leaf_count(); ++n) {
        const auto& mask = topology.masks()[n];
        if (!mask.any()) {
            continue;
        }
        // Same 8³ layout, offsets and mask bits: the leaf's words and values are copied whole
        // (an inactive voxel holds the background 0 on both sides).
        auto* leaf = tree.touchLeaf(to_vdb(topology.origins()[n]));
        auto& active = leaf->getValueMask();
        for (std::size_t w = 0; w < mask.words.size(); ++w) {
            active.template getWord<std::uint64_t>(static_cast<openvdb::Index>(w)) = mask.words[w];
        }
        Value* values = leaf->buffer().data();
        const float* base = &grid.values[n * kLeafVoxels * stride];
        for (std::size_t o = 0; o < static_cast<std::size_t>(kLeafVoxels); ++o) {
            values[o] = value_at(base + o * stride);
        }
    }
    return out;
}

float scalar_at(const float* v) {
    return v[0];
}
openvdb::Vec3s vector_at(const float* v) {
    return {v[0], v[1], v[2]};
}

// `grid` is validated by the caller.
openvdb::GridBase::Ptr to_vdb_grid(const VoxelGrid& grid) {
    if (grid.components == 1) {
        auto g = make_vdb_grid<openvdb::FloatGrid>(grid, &scalar_at);
        g->setGridClass(openvdb::GRID_FOG_VOLUME);
        return g;
    }
    auto g = make_vdb_grid<openvdb::Vec3SGrid>(grid, &vector_at);
    // A velocity-like field: its vectors transform with the grid's axes, not its voxel size.
    g->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);
    return g;
}

openvdb::MetaMap to_vdb_metadata(const GridFileMetadata& metadata) {
    openvdb::MetaMap out;
    for (const auto& [key, value] : metadata.strings) {
        out.insertMeta(key, openvdb::StringMetadata(value));
    }
    for (const auto& [key, value] : metadata.numbers) {
        out.insertMeta(key, openvdb::DoubleMetadata(value));
    }
    for (const auto& [key, value] : metadata.integers) {
        out.insertMeta(key, openvdb::Int64Metadata(value));
    }
    return out;
}

// Runs `body`, turning OpenVDB's exceptions into IoError naming the file.
template <typename Body>
auto vdb_call(const std::filesystem::path& path, std::string_view doing, Body&& body) {
    try {
        return body();
    } catch (const openvdb::Exception& e) {
        throw IoError(fmt::format("{} '{}': {}", doing, path.string(), e.what()));
    }
}

openvdb::io::File open_file(const std::filesystem::path& path) {
    initialise_openvdb();
    if (!std::filesystem::is_regular_file(path)) {
        throw IoError(fmt::format("'{}' is not a file", path.string()));
    }
    openvdb::io::File file(path.string());
    vdb_call(path, "cannot open OpenVDB file", [&] { return file.open(false); });
    return file;
}

std::string value_type_name(const openvdb::GridBase& grid) {
    return grid.valueType();
}

std::string describe_grids(openvdb::io::File& file) {
    std::vector<std::string> names;
    for (auto it = file.beginName(); it != file.endName(); ++it) {
        names.push_back(it.gridName());
    }
    return names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", "));
}

// The voxel size of a uniform, unrotated scale transform with the voxel centre at index × H.
double uniform_voxel_size(const openvdb::GridBase& grid, const std::filesystem::path& path) {
    const auto& transform = grid.transform();
    const auto size = transform.voxelSize();
    const auto origin = transform.indexToWorld(openvdb::Vec3d(0.0));
    const auto step = transform.indexToWorld(openvdb::Vec3d(1.0, 1.0, 1.0)) - origin;
    const bool uniform = transform.isLinear() && std::abs(size[0] - size[1]) <= 1e-12 * size[0] &&
                         std::abs(size[0] - size[2]) <= 1e-12 * size[0];
    const bool aligned = std::abs(step[0] - size[0]) <= 1e-9 * size[0] &&
                         std::abs(step[1] - size[0]) <= 1e-9 * size[0] &&
                         std::abs(step[2] - size[0]) <= 1e-9 * size[0];
    if (!uniform || !aligned || origin.length() > 1e-12 * size[0]) {
        throw ValueError(
            fmt::format("grid '{}' of '{}' has a transform other than a uniform "
                        "scale without offset (voxel size {} {} {}, origin {} {} {})",
                        grid.getName(), path.string(), size[0], size[1], size[2], origin[0],
                        origin[1], origin[2]));
    }
    return size[0];
}

template <typename GridT, typename Store>
VoxelGrid from_vdb_grid(GridT& grid, double voxel_size, int components, Store store_value) {
    grid.tree().voxelizeActiveTiles();  // tiles become leaves: VoxelGrid has leaves only
    struct Leaf {
        Coord origin;
        const typename GridT::TreeType::LeafNodeType* node;
    };
    std::vector<Leaf> leaves;
    for (auto it = grid.tree().cbeginLeaf(); it; ++it) {
        const auto o = it->origin();
        leaves.push_back({Coord{o.x(), o.y(), o.z()}, &*it});
    }
    std::sort(leaves.begin(), leaves.end(),
              [](const Leaf& a, const Leaf& b) { return a.origin < b.origin; });
    std::vector<Coord> origins(leaves.size());
    std::vector<ActiveMask> masks(leaves.size());
    VoxelGrid out{.name = grid.getName(),
                  .components = components,
                  .topology = nullptr,
                  .values = std::vector<float>(leaves.size() * kLeafVoxels * components, 0.0f)};
    for (std::size_t n = 0; n < leaves.size(); ++n) {
        origins[n] = leaves[n].origin;
        for (auto v = leaves[n].node->cbeginValueOn(); v; ++v) {
            const auto o = static_cast<int>(v.pos());
            masks[n].set(o);
            store_value(*v, &out.values[(n * kLeafVoxels + static_cast<std::size_t>(o)) *
                                        static_cast<std::size_t>(components)]);
        }
    }
    out.topology = std::make_shared<LeafTopology>(voxel_size, std::move(origins), std::move(masks));
    return out;
}

}  // namespace

void write_vdb(const std::filesystem::path& path, const std::vector<VoxelGrid>& grids,
               const GridFileMetadata& metadata) {
    initialise_openvdb();
    std::set<std::string> names;
    for (const auto& g : grids) {
        if (!names.insert(g.name).second) {
            throw ValueError(fmt::format("two grids named '{}' for '{}'", g.name, path.string()));
        }
        g.validate();
    }
    // Each grid's tree is its own: they are built side by side.
    openvdb::GridPtrVec out(grids.size());
    tbb::parallel_for(std::size_t{0}, grids.size(),
                      [&](std::size_t n) { out[n] = to_vdb_grid(grids[n]); });
    StagedFile staged(path, "vdb", 0);
    staged.close();  // OpenVDB writes the file by name; commit() flushes and renames it
    vdb_call(path, "cannot write OpenVDB file", [&] {
        openvdb::io::File file(staged.path().string());
        file.write(out, to_vdb_metadata(metadata));
        file.close();
        return 0;
    });
    staged.reopen();
    staged.commit();
}

std::vector<GridInfo> list_vdb(const std::filesystem::path& path) {
    auto file = open_file(path);
    const auto grids =
        vdb_call(path, "cannot read the grids of", [&] { return file.readAllGridMetadata(); });
    std::vector<GridInfo> out;
    for (const auto& g : *grids) {
        GridInfo info{.name = g->getName(),
                      .value_type = value_type_name(*g),
                      .voxel_size = g->transform().voxelSize()[0],
                      .active_voxels = 0};
        if (const auto count = g->getMetadata<openvdb::Int64Metadata>("file_voxel_count")) {
            info.active_voxels = static_cast<std::uint64_t>(count->value());
        }
        out.push_back(std::move(info));
    }
    return out;
}

VoxelGrid read_vdb_grid(const std::filesystem::path& path, const std::string& name) {
    auto file = open_file(path);
    if (!file.hasGrid(name)) {
        throw ValueError(fmt::format("'{}' has no grid '{}'; its grids: {}", path.string(), name,
                                     describe_grids(file)));
    }
    const auto base =
        vdb_call(path, "cannot read grid '" + name + "' of", [&] { return file.readGrid(name); });
    const double h = uniform_voxel_size(*base, path);
    if (auto g = openvdb::GridBase::grid<openvdb::FloatGrid>(base)) {
        return from_vdb_grid(*g, h, 1, [](float v, float* out) { out[0] = v; });
    }
    if (auto g = openvdb::GridBase::grid<openvdb::Vec3SGrid>(base)) {
        return from_vdb_grid(*g, h, 3, [](const openvdb::Vec3s& v, float* out) {
            out[0] = v[0];
            out[1] = v[1];
            out[2] = v[2];
        });
    }
    throw ValueError(
        fmt::format("grid '{}' of '{}' holds {} values; Granary reads float and "
                    "vec3s grids",
                    name, path.string(), base->valueType()));
}

GridFileMetadata read_vdb_metadata(const std::filesystem::path& path) {
    auto file = open_file(path);
    const auto meta =
        vdb_call(path, "cannot read the metadata of", [&] { return file.getMetadata(); });
    GridFileMetadata out;
    for (auto it = meta->beginMeta(); it != meta->endMeta(); ++it) {
        const auto& value = *it->second;
        if (const auto* s = dynamic_cast<const openvdb::StringMetadata*>(&value)) {
            out.strings[it->first] = s->value();
        } else if (const auto* d = dynamic_cast<const openvdb::DoubleMetadata*>(&value)) {
            out.numbers[it->first] = d->value();
        } else if (const auto* f = dynamic_cast<const openvdb::FloatMetadata*>(&value)) {
            out.numbers[it->first] = f->value();
        } else if (const auto* i = dynamic_cast<const openvdb::Int64Metadata*>(&value)) {
            out.integers[it->first] = i->value();
        } else if (const auto* j = dynamic_cast<const openvdb::Int32Metadata*>(&value)) {
            out.integers[it->first] = j->value();
        }
    }
    return out;
}

}  // namespace granary::grid
