#pragma once
// A renderable scene from one step of a store: the particles as spheres coloured by an
// attribute (a vector by its magnitude), optionally translucent by another, the step's surfaces
// as triangle meshes and given polylines as tubes. Shared by `granary render` and the viewer.

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "formats/store/store_reader.h"
#include "scene/scene.h"

namespace granary::filters {

struct StoreSceneRequest {
    std::size_t step = 0;
    /// Attribute that colours the particles (magnitude of a vector); empty: one colour.
    std::string color_by;
    std::string colormap = "viridis";
    /// Colour range; unset: the range of the attribute at the step.
    std::optional<std::pair<float, float>> color_range;
    /// Attribute that sets the particles' opacity through `opacity` (empty: opaque).
    std::string opacity_by;
    std::optional<std::pair<float, float>> opacity_range;
    float opacity_lo = 0.1f;
    float opacity_hi = 1.0f;
    /// Attribute holding each particle's radius ("radius"; "diameter" is halved); when the store
    /// has neither, `radius` is used for every particle.
    std::string radius_by = "radius";
    float radius = 0.0f;
    bool surfaces = true;
    glm::vec3 surface_color{0.75f, 0.75f, 0.78f};
    float surface_opacity = 1.0f;
};

/// The scalar each particle of `p` gets from attribute `name` (a vector: its length). `p` was
/// read with attributes `read` (as given to Store::read_step; empty: all). Throws ValueError
/// naming the valid attributes for an unknown name.
std::vector<float> particle_scalar(const store::Store& store, const store::ParticleStep& p,
                                   const std::vector<std::string>& read, const std::string& name);

/// Smallest and largest finite value of `values` ({0, 1} when there is none).
std::pair<float, float> finite_range(const std::vector<float>& values);

/// The scene of `request.step` (the camera is left at its defaults: callers fit or set it).
render::Scene scene_from_store(const store::Store& store, const StoreSceneRequest& request);

}  // namespace granary::filters
