#pragma once
// The table of backends by name (one row per backend: name, one-line help, whether it was
// compiled in, factory). A backend whose dependency is missing stays in the table, marked
// absent, so that asking for it says why instead of "unknown".

#include "backends/renderer.h"

#include <memory>
#include <span>
#include <string_view>

namespace granary::render {

struct BackendEntry {
    std::string_view name;
    std::string_view help;
    bool compiled_in;
    /// Why it is absent when !compiled_in (e.g. "built without Embree").
    std::string_view absent_reason;
    std::unique_ptr<Renderer> (*create)();
};

std::span<const BackendEntry> backend_table();

/// The backend called `name`. Throws ValueError for an unknown name (listing the valid ones
/// and the closest) or an absent one (saying why).
std::unique_ptr<Renderer> create_renderer(std::string_view name);

}  // namespace granary::render
