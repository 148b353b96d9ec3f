#include "tools/generate/mesh_builder.h"

#include <fmt/format.h>

#include "core/error.h"

namespace granary::generate {
namespace {

std::vector<glm::dvec3> surface_nodes(int nu, int nv, const SurfaceMap& map) {
    std::vector<glm::dvec3> nodes;
    nodes.reserve(static_cast<std::size_t>(nu + 1) * static_cast<std::size_t>(nv + 1));
    for (int j = 0; j <= nv; ++j) {
        for (int i = 0; i <= nu; ++i) {
            nodes.push_back(map(static_cast<double>(i) / nu, static_cast<double>(j) / nv));
        }
    }
    return nodes;
}

void check_cells(int n, const char* what) {
    if (n < 1) {
        throw ValueError(fmt::format("a mesh needs at least one cell along {}", what));
    }
}

}  // namespace

Surface quad_grid(std::string name, int nu, int nv, const SurfaceMap& map) {
    check_cells(nu, "u");
    check_cells(nv, "v");
    Surface s{std::move(name), ensight::ElementType::quad4, surface_nodes(nu, nv, map), {}};
    const int row = nu + 1;
    for (int j = 0; j < nv; ++j) {
        for (int i = 0; i < nu; ++i) {
            const int a = j * row + i;
            s.connectivity.insert(s.connectivity.end(), {a, a + 1, a + row + 1, a + row});
        }
    }
    return s;
}

Surface triangle_grid(std::string name, int nu, int nv, const SurfaceMap& map) {
    check_cells(nu, "u");
    check_cells(nv, "v");
    Surface s{std::move(name), ensight::ElementType::tria3, surface_nodes(nu, nv, map), {}};
    const int row = nu + 1;
    for (int j = 0; j < nv; ++j) {
        for (int i = 0; i < nu; ++i) {
            const int a = j * row + i;
            s.connectivity.insert(s.connectivity.end(), {a, a + 1, a + row + 1});
            s.connectivity.insert(s.connectivity.end(), {a, a + row + 1, a + row});
        }
    }
    return s;
}

Surface hexa_grid(std::string name, int nu, int nv, int nw, const VolumeMap& map) {
    check_cells(nu, "u");
    check_cells(nv, "v");
    check_cells(nw, "w");
    Surface s{std::move(name), ensight::ElementType::hexa8, {}, {}};
    for (int k = 0; k <= nw; ++k) {
        for (int j = 0; j <= nv; ++j) {
            for (int i = 0; i <= nu; ++i) {
                s.nodes.push_back(map(static_cast<double>(i) / nu, static_cast<double>(j) / nv,
                                      static_cast<double>(k) / nw));
            }
        }
    }
    const int row = nu + 1;
    const int layer = row * (nv + 1);
    for (int k = 0; k < nw; ++k) {
        for (int j = 0; j < nv; ++j) {
            for (int i = 0; i < nu; ++i) {
                const int a = k * layer + j * row + i;
                const int b = a + layer;
                s.connectivity.insert(s.connectivity.end(), {a, a + 1, a + row + 1, a + row, b,
                                                             b + 1, b + row + 1, b + row});
            }
        }
    }
    return s;
}

void append(Surface& a, const Surface& b) {
    if (a.type != b.type) {
        throw ValueError(fmt::format("cannot append {} elements to {} surface '{}'",
                                     ensight::keyword(b.type), ensight::keyword(a.type), a.name));
    }
    const auto offset = static_cast<std::int32_t>(a.nodes.size());
    a.nodes.insert(a.nodes.end(), b.nodes.begin(), b.nodes.end());
    for (const auto n : b.connectivity) {
        a.connectivity.push_back(n + offset);
    }
}

}  // namespace granary::generate
