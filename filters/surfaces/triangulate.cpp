#include "filters/surfaces/triangulate.h"

#include <fmt/format.h>

#include "core/error.h"

namespace granary::filters {
namespace {

// Corner nodes per element and nodes per element, for the fixed-size surface types.
struct SurfaceType {
    const char* name;
    std::size_t corners;
    std::size_t nodes;
};
constexpr SurfaceType kSurfaceTypes[] = {
    {"tria3", 3, 3}, {"tria6", 3, 6}, {"quad4", 4, 4}, {"quad8", 4, 8}};

// Elements of the types that are not surfaces, by nodes per element (for the element index).
std::size_t nodes_of_other(const std::string& type) {
    static const std::pair<const char*, std::size_t> table[] = {
        {"point", 1},    {"bar2", 2},     {"bar3", 3},       {"tetra4", 4},
        {"tetra10", 10}, {"pyramid5", 5}, {"pyramid13", 13}, {"penta6", 6},
        {"penta15", 15}, {"hexa8", 8},    {"hexa20", 20}};
    for (const auto& [name, n] : table) {
        if (type == name) {
            return n;
        }
    }
    return 0;
}

}  // namespace

TriangleSurface triangulate(const store::PartStep& part) {
    TriangleSurface s;
    const auto nodes = part.xyz.size() / 3;
    std::uint32_t element = 0;
    auto add = [&](std::int32_t a, std::int32_t b, std::int32_t c) {
        for (const auto n : {a, b, c}) {
            if (n < 0 || static_cast<std::size_t>(n) >= nodes) {
                throw ValueError(fmt::format("part '{}': element {} names node {} of {}", part.name,
                                             element, n, nodes));
            }
        }
        s.triangles.insert(s.triangles.end(),
                           {static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b),
                            static_cast<std::uint32_t>(c)});
        s.element.push_back(element);
    };
    for (const auto& block : part.elements) {
        const SurfaceType* type = nullptr;
        for (const auto& t : kSurfaceTypes) {
            type = block.type == t.name ? &t : type;
        }
        if (type != nullptr) {
            if (block.connectivity.size() != block.count * type->nodes) {
                throw ValueError(
                    fmt::format("part '{}': {} {} elements need {} node indices, "
                                "the block has {}",
                                part.name, block.count, block.type, block.count * type->nodes,
                                block.connectivity.size()));
            }
            for (std::size_t e = 0; e < block.count; ++e, ++element) {
                const auto* c = block.connectivity.data() + e * type->nodes;
                add(c[0], c[1], c[2]);
                if (type->corners == 4) {
                    add(c[0], c[2], c[3]);
                }
            }
            continue;
        }
        if (block.type == "nsided") {
            std::size_t at = 0;
            for (const auto n : block.counts) {
                if (n < 0 || at + static_cast<std::size_t>(n) > block.connectivity.size()) {
                    throw ValueError(
                        fmt::format("part '{}': nsided counts run past the "
                                    "connectivity",
                                    part.name));
                }
                const auto* c = block.connectivity.data() + at;
                for (std::int32_t k = 1; k + 1 < n; ++k) {
                    add(c[0], c[k], c[k + 1]);
                }
                at += static_cast<std::size_t>(n);
                ++element;
            }
            continue;
        }
        const auto count = block.type == "nfaced" ? block.counts.size() : block.count;
        if (block.type != "nfaced" && nodes_of_other(block.type) == 0) {
            throw ValueError(
                fmt::format("part '{}': unknown element type '{}'", part.name, block.type));
        }
        s.skipped.emplace_back(block.type, count);
        element += static_cast<std::uint32_t>(count);
    }
    return s;
}

}  // namespace granary::filters
