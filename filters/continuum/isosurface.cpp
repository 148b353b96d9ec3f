// The one file of the continuum geometry that includes OpenVDB (compile cost, ../shared/
// build-notes.md): the grid is copied into an openvdb::FloatGrid leaf by leaf and meshed by
// openvdb::tools::volumeToMesh.
#include "filters/continuum/isosurface.h"

#include <fmt/format.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <cmath>

#include "core/error.h"

namespace granary::continuum {
namespace {

// volumeToMesh treats values below the isovalue as inside and orients the surface outwards, the
// level-set convention. A density-like field is inside where it is high, so the grid is copied
// negated (−f, isovalue −value): the background 0 stays outside for a positive value, and the
// normals point to lower f, out of the blob.
openvdb::FloatGrid::Ptr negated_float_grid(const grid::VoxelGrid& g) {
    auto out = openvdb::FloatGrid::create(0.0f);
    out->setTransform(openvdb::math::Transform::createLinearTransform(g.voxel_size()));
    auto& tree = out->tree();
    const auto& origins = g.topology->origins();
    const auto& masks = g.topology->masks();
    const auto components = static_cast<std::size_t>(g.components);
    for (std::size_t n = 0; n < origins.size(); ++n) {
        if (!masks[n].any()) {
            continue;
        }
        auto* leaf = tree.touchLeaf(openvdb::Coord(origins[n][0], origins[n][1], origins[n][2]));
        const float* values = &g.values[n * grid::kLeafVoxels * components];
        for (int o = 0; o < grid::kLeafVoxels; ++o) {
            if (!masks[n].test(o)) {
                continue;
            }
            const float* v = values + static_cast<std::size_t>(o) * components;
            const float f =
                components == 1 ? v[0] : std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            leaf->setValueOn(static_cast<openvdb::Index>(o), -f);
        }
    }
    return out;
}

std::array<float, 3> sub(const std::array<float, 3>& a, const std::array<float, 3>& b) {
    return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}

float squared_length(const std::array<float, 3>& a) {
    return a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
}

std::array<double, 3> cross(const std::array<float, 3>& a, const std::array<float, 3>& b) {
    return {static_cast<double>(a[1]) * b[2] - static_cast<double>(a[2]) * b[1],
            static_cast<double>(a[2]) * b[0] - static_cast<double>(a[0]) * b[2],
            static_cast<double>(a[0]) * b[1] - static_cast<double>(a[1]) * b[0]};
}

// Adaptive meshing can collapse a polygon's corners into one point: such a triangle has no
// area and would leave a dangling edge, so it is dropped.
void add_triangle(SurfaceMesh& mesh, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    if (a != b && b != c && c != a) {
        mesh.triangles.push_back({a, b, c});
    }
}

// A quad a b c d becomes two triangles split along its shorter diagonal (better shaped).
void add_quad(SurfaceMesh& mesh, const openvdb::Vec4I& q) {
    const auto& v = mesh.vertices;
    const float ac = squared_length(sub(v[q[0]], v[q[2]]));
    const float bd = squared_length(sub(v[q[1]], v[q[3]]));
    if (ac <= bd) {
        add_triangle(mesh, q[0], q[1], q[2]);
        add_triangle(mesh, q[0], q[2], q[3]);
    } else {
        add_triangle(mesh, q[0], q[1], q[3]);
        add_triangle(mesh, q[1], q[2], q[3]);
    }
}

// Vertex normals as the area-weighted mean of the faces around each vertex: the faces' normal
// is the cross product of two edges, whose length is twice the area.
void compute_normals(SurfaceMesh& mesh) {
    std::vector<std::array<double, 3>> sum(mesh.vertices.size(), {0.0, 0.0, 0.0});
    for (const auto& t : mesh.triangles) {
        const auto& p = mesh.vertices;
        const auto n = cross(sub(p[t[1]], p[t[0]]), sub(p[t[2]], p[t[0]]));
        for (const auto v : t) {
            for (int a = 0; a < 3; ++a) {
                sum[v][a] += n[a];
            }
        }
    }
    mesh.normals.resize(mesh.vertices.size());
    for (std::size_t v = 0; v < sum.size(); ++v) {
        const double length =
            std::sqrt(sum[v][0] * sum[v][0] + sum[v][1] * sum[v][1] + sum[v][2] * sum[v][2]);
        const double inv = length > 0.0 ? 1.0 / length : 0.0;
        mesh.normals[v] = {static_cast<float>(sum[v][0] * inv), static_cast<float>(sum[v][1] * inv),
                           static_cast<float>(sum[v][2] * inv)};
    }
}

}  // namespace

SurfaceMesh isosurface(const grid::VoxelGrid& grid, float value, double adaptivity) {
    grid.validate();
    if (!std::isfinite(value)) {
        throw ValueError(
            fmt::format("iso-surface of '{}': value {} must be finite", grid.name, value));
    }
    if (!(adaptivity >= 0.0 && adaptivity <= 1.0)) {
        throw ValueError(fmt::format("iso-surface of '{}': adaptivity {} must be in [0, 1]",
                                     grid.name, adaptivity));
    }
    openvdb::initialize();
    const auto vdb = negated_float_grid(grid);
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> triangles;
    std::vector<openvdb::Vec4I> quads;
    openvdb::tools::volumeToMesh(*vdb, points, triangles, quads, -static_cast<double>(value),
                                 adaptivity);
    SurfaceMesh mesh;
    mesh.vertices.reserve(points.size());
    for (const auto& p : points) {
        mesh.vertices.push_back({p[0], p[1], p[2]});
    }
    mesh.triangles.reserve(triangles.size() + 2 * quads.size());
    for (const auto& t : triangles) {
        add_triangle(mesh, t[0], t[1], t[2]);
    }
    for (const auto& q : quads) {
        add_quad(mesh, q);
    }
    compute_normals(mesh);
    return mesh;
}

}  // namespace granary::continuum
