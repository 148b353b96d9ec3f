#include "backends/registry.h"

#include "core/edit_distance.h"
#include "core/error.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#ifdef GRANARY_HAVE_EMBREE
#include "backends/embree/embree_renderer.h"
#endif
#ifdef GRANARY_HAVE_OPENGL
#include "backends/opengl/opengl_renderer.h"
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

#ifdef GRANARY_HAVE_OPENGL
std::unique_ptr<Renderer> create_opengl() {
    return std::make_unique<OpenGLRenderer>();
}
constexpr bool kHaveOpenGL = true;
constexpr std::unique_ptr<Renderer> (*kCreateOpenGL)() = &create_opengl;
#else
constexpr bool kHaveOpenGL = false;
constexpr std::unique_ptr<Renderer> (*kCreateOpenGL)() = nullptr;
#endif

const std::array<BackendEntry, 2> kTable{{
    {"embree",
     "CPU ray tracer (Embree): exact spheres, shadows, ambient occlusion, reference images",
     kHaveEmbree, "built without Embree (install libembree-dev and reconfigure)", kCreateEmbree},
    {"opengl",
     "GPU rasteriser through headless EGL: sphere impostors (--mode sprite, flat, exact), sorted "
     "transparency, interactive speed",
     kHaveOpenGL, "built without OpenGL (install libepoxy-dev and libegl-dev and reconfigure)",
     kCreateOpenGL},
}};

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
    std::vector<std::string_view> names;
    for (const BackendEntry& e : kTable) {
        valid += valid.empty() ? "" : ", ";
        valid += e.name;
        names.push_back(e.name);
    }
    const auto closest = closest_name(name, names);
    throw ValueError(
        fmt::format("unknown backend '{}'; valid: {}{}", name, valid,
                    closest.empty() ? "" : fmt::format(" (did you mean '{}'?)", closest)));
}

}  // namespace granary::render
