#include "backends/registry.h"

#include "core/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <numeric>
#include <string>
#include <vector>

#ifdef GRANARY_HAVE_EMBREE
#include "backends/embree/embree_renderer.h"
#endif

namespace granary::render {

namespace {

#ifdef GRANARY_HAVE_EMBREE
std::unique_ptr<Renderer> create_embree() {
    return std::make_unique<EmbreeRenderer>();
}
constexpr bool kHaveEmbree = true;
constexpr std::unique_ptr<Renderer> (*kCreateEmbree)() = &create_embree;
#else
constexpr bool kHaveEmbree = false;
constexpr std::unique_ptr<Renderer> (*kCreateEmbree)() = nullptr;
#endif

const std::array<BackendEntry, 2> kTable{{
    {"embree",
     "CPU ray tracer (Embree): exact spheres, shadows, ambient occlusion, reference images",
     kHaveEmbree, "built without Embree (install libembree-dev and reconfigure)", kCreateEmbree},
    {"opengl", "GPU rasteriser with sphere impostors, for interactive viewing", false,
     "the OpenGL backend is not written yet (it arrives with issue 6)", nullptr},
}};

std::size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<std::size_t> row(b.size() + 1);
    std::iota(row.begin(), row.end(), std::size_t{0});
    for (std::size_t i = 1; i <= a.size(); ++i) {
        std::size_t diagonal = row[0];
        row[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t above = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
            diagonal = above;
        }
    }
    return row[b.size()];
}

}  // namespace

std::span<const BackendEntry> backend_table() {
    return kTable;
}

std::unique_ptr<Renderer> create_renderer(std::string_view name) {
    for (const BackendEntry& e : kTable) {
        if (e.name != name) {
            continue;
        }
        if (!e.compiled_in || e.create == nullptr) {
            throw ValueError(
                fmt::format("backend '{}' is not available: {}", name, e.absent_reason));
        }
        return e.create();
    }
    std::string valid;
    std::string_view closest;
    std::size_t closest_distance = 3;  // more than two edits away is not a typo
    for (const BackendEntry& e : kTable) {
        valid += valid.empty() ? "" : ", ";
        valid += e.name;
        const std::size_t d = edit_distance(name, e.name);
        if (d < closest_distance) {
            closest = e.name;
            closest_distance = d;
        }
    }
    throw ValueError(
        fmt::format("unknown backend '{}'; valid: {}{}", name, valid,
                    closest.empty() ? "" : fmt::format(" (did you mean '{}'?)", closest)));
}

}  // namespace granary::render
