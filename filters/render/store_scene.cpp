#include "filters/render/store_scene.h"

#include "filters/store_attributes.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "filters/surfaces/triangulate.h"

namespace granary::filters {
namespace {

std::size_t attribute_index(const store::Store& store, const std::vector<std::string>& read,
                            const std::string& name) {
    const auto names = store.attribute_names(read);
    for (std::size_t a = 0; a < names.size(); ++a) {
        if (names[a] == name) {
            return a;
        }
    }
    std::string valid;
    for (const auto& n : names) {
        valid += (valid.empty() ? "" : ", ") + n;
    }
    throw ValueError(
        fmt::format("the store has no particle attribute '{}'; it has: {}", name, valid));
}

bool has_attribute(const store::Store& store, const std::string& name) {
    const auto names = store.attribute_names({});
    return std::find(names.begin(), names.end(), name) != names.end();
}

}  // namespace

std::vector<float> particle_scalar(const store::Store& store, const store::ParticleStep& p,
                                   const std::vector<std::string>& read, const std::string& name) {
    const auto a = attribute_index(store, read, name);
    const auto nc = static_cast<std::size_t>(store.manifest().attribute(name)->components);
    const auto& v = p.attributes.at(a);
    std::vector<float> out(p.count());
    for (std::size_t i = 0; i < out.size(); ++i) {
        if (nc == 1) {
            out[i] = v[i];
            continue;
        }
        double sum = 0.0;
        for (std::size_t k = 0; k < nc; ++k) {
            sum += static_cast<double>(v[nc * i + k]) * v[nc * i + k];
        }
        out[i] = static_cast<float>(std::sqrt(sum));
    }
    return out;
}

std::pair<float, float> finite_range(const std::vector<float>& values) {
    float lo = std::numeric_limits<float>::infinity();
    float hi = -lo;
    for (const float v : values) {
        if (std::isfinite(v)) {
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
    }
    return lo <= hi ? std::pair{lo, hi} : std::pair{0.0f, 1.0f};
}

render::Scene scene_from_store(const store::Store& store, const StoreSceneRequest& request) {
    return with_context(fmt::format("building the scene of step {}", request.step), [&] {
        const auto p = store.read_step(request.step);
        render::Scene scene;
        render::ParticleBatch batch;
        batch.name = "particles";
        // Radii: the named attribute; by default the radius or diameter attribute however the
        // run spells it; else one given value.
        std::vector<float> radii;
        const std::string& radius_name = request.radius_by;
        const auto found = radius_name == "radius" ? size_attribute(store) : std::nullopt;
        if (has_attribute(store, radius_name)) {
            radii = particle_scalar(store, p, {}, radius_name);
        } else if (found) {
            radii_from(*found, particle_scalar(store, p, {}, found->name), radii);
        } else if (request.radius > 0.0f) {
            radii.assign(p.count(), request.radius);
        } else {
            throw ValueError(fmt::format(
                "the store has no attribute '{}' (or 'diameter') to size the particles: give "
                "a radius",
                radius_name));
        }
        batch.spheres.resize(p.count());
        for (std::size_t i = 0; i < p.count(); ++i) {
            batch.spheres[i] = {p.position[3 * i], p.position[3 * i + 1], p.position[3 * i + 2],
                                radii[i]};
        }
        batch.ids = p.ids;
        if (!request.color_by.empty()) {
            batch.coloring.scalar = particle_scalar(store, p, {}, request.color_by);
            const auto range = request.color_range.value_or(finite_range(batch.coloring.scalar));
            batch.coloring.mapping = {request.colormap, range.first, range.second};
        }
        if (!request.opacity_by.empty()) {
            batch.opacity.scalar = particle_scalar(store, p, {}, request.opacity_by);
            const auto range = request.opacity_range.value_or(finite_range(batch.opacity.scalar));
            batch.opacity.mapping = {range.first, range.second, request.opacity_lo,
                                     request.opacity_hi};
        }
        if (batch.size() > 0) {
            scene.particles.push_back(std::move(batch));
        }
        if (request.surfaces) {
            for (const auto& part : store.read_parts(request.step)) {
                const auto surface = triangulate(part);
                if (surface.triangles.empty()) {
                    continue;
                }
                render::TriangleMesh mesh;
                mesh.name = part.name;
                mesh.vertices.resize(part.xyz.size() / 3);
                for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
                    mesh.vertices[v] = {part.xyz[3 * v], part.xyz[3 * v + 1], part.xyz[3 * v + 2]};
                }
                mesh.triangles.resize(surface.triangles.size() / 3);
                for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
                    mesh.triangles[t] = {surface.triangles[3 * t], surface.triangles[3 * t + 1],
                                         surface.triangles[3 * t + 2]};
                }
                mesh.coloring.color = request.surface_color;
                mesh.opacity = request.surface_opacity;
                scene.meshes.push_back(std::move(mesh));
            }
        }
        return scene;
    });
}

}  // namespace granary::filters
