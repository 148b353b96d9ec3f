#include "tools/generate/dem_case.h"

namespace granary::generate {

void ParticleState::reserve(std::size_t n) {
    id.reserve(n);
    position.reserve(n);
    velocity.reserve(n);
    angular_velocity.reserve(n);
    radius.reserve(n);
    material.reserve(n);
}

void ParticleState::push_back(std::int32_t particle_id, const glm::dvec3& p, const glm::dvec3& v,
                              const glm::dvec3& w, double r, std::int32_t m) {
    id.push_back(particle_id);
    position.push_back(p);
    velocity.push_back(v);
    angular_velocity.push_back(w);
    radius.push_back(r);
    material.push_back(m);
}

std::size_t Surface::element_count() const {
    return connectivity.size() / static_cast<std::size_t>(ensight::nodes_per_element(type));
}

std::vector<NodeVectorField> DemCase::node_fields(double /*t*/,
                                                  const std::vector<Surface>& /*surfaces*/) const {
    return {};
}

}  // namespace granary::generate
