#include "formats/ensight/geometry_nodes.h"

#include <algorithm>

namespace granary::ensight {

void localize_es6_part(Part& part, GlobalNodes& g, bool keep_ids) {
    if (g.local_of.size() != g.size()) {
        g.local_of.assign(g.size(), -1);
    }
    std::vector<std::int32_t> used;
    for (const auto& b : part.blocks) {
        for (const auto n : b.connectivity) {
            auto& slot = g.local_of[static_cast<std::size_t>(n)];
            if (slot < 0) {
                slot = 0;
                used.push_back(n);
            }
        }
    }
    std::sort(used.begin(), used.end());
    for (std::size_t i = 0; i < used.size(); ++i) {
        g.local_of[static_cast<std::size_t>(used[i])] = static_cast<std::int32_t>(i);
    }
    for (auto& b : part.blocks) {
        for (auto& n : b.connectivity) {
            n = g.local_of[static_cast<std::size_t>(n)];
        }
    }
    part.x.resize(used.size());
    part.y.resize(used.size());
    part.z.resize(used.size());
    if (keep_ids) {
        part.node_ids.resize(used.size());
    }
    for (std::size_t i = 0; i < used.size(); ++i) {
        const auto n = static_cast<std::size_t>(used[i]);
        part.x[i] = g.xyz[3 * n];
        part.y[i] = g.xyz[3 * n + 1];
        part.z[i] = g.xyz[3 * n + 2];
        if (keep_ids) {
            part.node_ids[i] = g.ids[n];
        }
        g.local_of[n] = -1;
    }
    part.source_nodes = std::move(used);
}

}  // namespace granary::ensight
