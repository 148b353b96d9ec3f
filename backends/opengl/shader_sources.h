#pragma once
// The backend's shaders (backends/opengl/shaders/), embedded into the library at build time.

#include <string_view>

namespace granary::render::gl {

/// The text of shader file `name` (e.g. "sphere.frag"); throws granary::Error if there is none.
std::string_view shader_source(std::string_view name);

}  // namespace granary::render::gl
