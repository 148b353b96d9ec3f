#pragma once
// The sample DEM runs of `granary generate`: each case is an analytic kinematic model, so every
// test knows the true positions, velocities (the exact time derivative of the positions), ids
// and surfaces at any time. docs/generate.md documents the models.

#include <glm/vec3.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "formats/ensight/element_type.h"

namespace granary::generate {

/// Particles present at one instant, in the case's natural (ascending id) order.
struct ParticleState {
    std::vector<std::int32_t> id;              ///< persistent, positive, unique
    std::vector<glm::dvec3> position;          ///< m
    std::vector<glm::dvec3> velocity;          ///< m/s, exact d(position)/dt
    std::vector<glm::dvec3> angular_velocity;  ///< rad/s
    std::vector<double> radius;                ///< m
    std::vector<std::int32_t> material;        ///< material type, 1-based

    [[nodiscard]] std::size_t size() const { return id.size(); }
    void reserve(std::size_t n);
    void push_back(std::int32_t id, const glm::dvec3& position, const glm::dvec3& velocity,
                   const glm::dvec3& angular_velocity, double radius, std::int32_t material);
};

/// One boundary or fluid part at one instant: nodes and one block of elements.
struct Surface {
    std::string name;
    ensight::ElementType type = ensight::ElementType::quad4;
    std::vector<glm::dvec3> nodes;
    /// Zero-based node indices, nodes_per_element(type) per element.
    std::vector<std::int32_t> connectivity;

    [[nodiscard]] std::size_t element_count() const;
};

/// A per-node vector field: one value per node of every surface, in surface order.
struct NodeVectorField {
    std::string name;
    std::vector<std::vector<glm::dvec3>> values;
};

/// An analytic DEM run.
class DemCase {
  public:
    virtual ~DemCase() = default;
    /// The case name used on the command line ("ribbon-blender").
    [[nodiscard]] virtual std::string_view name() const = 0;
    /// One line for summaries and file headers (at most 79 characters).
    [[nodiscard]] virtual std::string description() const = 0;
    /// The particles in the domain at time t (s).
    [[nodiscard]] virtual ParticleState particles(double t) const = 0;
    /// The surfaces at time t; their connectivity never changes with t.
    [[nodiscard]] virtual std::vector<Surface> surfaces(double t) const = 0;
    /// Whether any surface's nodes move with t.
    [[nodiscard]] virtual bool surfaces_move() const = 0;
    /// Per-node fields at time t, evaluated on `surfaces` (the CFD side of a coupled run).
    [[nodiscard]] virtual std::vector<NodeVectorField> node_fields(
        double t, const std::vector<Surface>& surfaces) const;
    /// The step used when the user gives no --dt (s).
    [[nodiscard]] virtual double default_dt() const = 0;
};

/// What the user may set for any case.
struct CaseParameters {
    /// Particle count (for the conveyor: the steady-state count); 0 means the case's default.
    std::int64_t particles = 0;
    std::uint64_t seed = 1;
};

/// The case names `make_case` knows, in help order.
std::vector<std::string_view> case_names();
/// Builds the named case; throws ValueError naming the valid cases for an unknown name.
std::unique_ptr<DemCase> make_case(std::string_view name, const CaseParameters& parameters);

}  // namespace granary::generate
