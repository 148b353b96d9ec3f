#pragma once
// A small soft-sphere DEM for spheres in a horizontal rotating drum, written for the
// `rotating-drum` case: collisional flow whose velocities jump, unlike the analytic cases.
//
// Contacts (sphere–sphere and sphere–wall) are linear spring–dashpots in the normal direction
// and Coulomb friction on a tangential spring (k_t = 2/7 k_n, which gives normal and tangential
// oscillations the same period for solid spheres). The drum is a cylinder about the y axis from
// y = 0 to y = L closed by two flat end walls, all turning at Ω about +y; gravity points −z.
// Time stepping is velocity Verlet (kick, drift, forces, kick); the damping forces use the
// half-step velocities, as most DEM codes do. Candidate pairs come from a Verlet list
// (tools/generate/dem_neighbours.h) rebuilt when a sphere has moved half the skin.
// Forces run in parallel (TBB) but every sum is taken in a fixed order, so a run is
// bit-for-bit reproducible whatever the thread count.

#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

#include "tools/generate/dem_neighbours.h"

namespace granary::generate::dem {

/// One contact law: linear spring–dashpot plus Coulomb friction on a tangential spring.
struct ContactLaw {
    double stiffness = 1000.0;  ///< normal spring k_n (N/m); the tangential one is 2/7 of it
    double restitution = 0.5;   ///< normal coefficient of restitution, in (0, 1]
    double friction = 0.5;      ///< Coulomb coefficient μ
};

/// The rotating container.
struct Drum {
    double radius = 0.05;           ///< m
    double length = 0.04;           ///< m, along y
    double angular_velocity = 3.0;  ///< rad/s about +y
    ContactLaw cylinder;            ///< sphere against the cylindrical wall
    ContactLaw ends;                ///< sphere against the end walls
};

/// Everything a run needs besides the spheres.
struct Settings {
    Drum drum;
    ContactLaw spheres;
    double density = 2500.0;  ///< kg/m³
    double gravity = 9.81;    ///< m/s², along −z
    double step = 1e-5;       ///< the DEM time step (s)
    double skin = 2e-4;       ///< Verlet list skin (m)
};

/// The spheres' state, in index order.
struct Spheres {
    std::vector<glm::dvec3> position;          ///< m
    std::vector<glm::dvec3> velocity;          ///< m/s
    std::vector<glm::dvec3> angular_velocity;  ///< rad/s
    std::vector<double> radius;                ///< m

    [[nodiscard]] std::size_t size() const { return position.size(); }
};

/// Duration (s) of a contact of law `law` between effective mass `mass` and a fixed wall.
double contact_duration(const ContactLaw& law, double mass);

/// A soft-sphere run; copies are independent snapshots.
class SoftSphereDem {
  public:
    SoftSphereDem(const Settings& settings, Spheres initial);

    /// Advances `count` steps of the configured size.
    void run(std::int64_t count);
    /// Advances one step of size h, 0 < h ≤ the configured step (to reach a time between steps).
    void step(double h);

    [[nodiscard]] const Spheres& spheres() const { return state_; }
    [[nodiscard]] const Settings& settings() const { return settings_; }
    /// Steps of the configured size taken since construction.
    [[nodiscard]] std::int64_t steps() const { return steps_; }
    /// Total kinetic energy, translational and rotational (J).
    [[nodiscard]] double kinetic_energy() const;
    /// Verlet list rebuilds since construction (for cost reports).
    [[nodiscard]] std::int64_t rebuilds() const { return rebuilds_; }
    /// Candidate pairs in the current Verlet list.
    [[nodiscard]] std::size_t candidate_pairs() const { return pairs_.size(); }

  private:
    /// A law's coefficients as the force loop uses them.
    struct Coefficients {
        double kn = 0.0;
        double kt = 0.0;
        double normal_damping = 0.0;      ///< 2ζ √k_n, so that γ_n = this · √m
        double tangential_damping = 0.0;  ///< 2ζ √k_t
        double mu = 0.0;
    };
    struct Contact {
        double overlap;
        glm::dvec3 normal;  ///< unit, pointing into sphere i
        glm::dvec3 relative_velocity;
        double root_mass;  ///< √ of the effective mass
    };
    struct Response {
        glm::dvec3 normal_force;
        glm::dvec3 tangential_force;
    };

    static Coefficients coefficients(const ContactLaw& law);
    static Response respond(const Coefficients& c, const Contact& k, glm::dvec3& spring, double h);
    void compute_forces(double h);
    void pair_force(std::size_t k, double h);
    void gather(std::size_t i);
    void index_pairs();
    void wall_forces(std::size_t i, double h);
    void add_wall_contact(std::size_t i, const Coefficients& c, double overlap,
                          const glm::dvec3& normal, glm::dvec3& spring, double h);
    void kick(double h);
    void rebuild_if_needed();

    Settings settings_;
    Spheres state_;
    Coefficients sphere_law_, cylinder_law_, end_law_;
    std::vector<double> mass_, root_mass_, inverse_mass_, inverse_inertia_;
    std::vector<glm::dvec3> force_, torque_;
    std::vector<Pair> pairs_;
    std::vector<glm::dvec3> pair_force_;  ///< on sphere i of each pair
    std::vector<glm::dvec3> pair_arm_;    ///< n × F_t of each pair
    /// The pairs of sphere i are incident_[incident_start_[i] .. incident_start_[i + 1]).
    std::vector<std::int32_t> incident_start_, incident_;
    std::vector<glm::dvec3> built_at_;  ///< positions at the last list build
    std::vector<glm::dvec3> cylinder_spring_, end_spring_;
    std::int64_t steps_ = 0;
    std::int64_t rebuilds_ = 0;
};

}  // namespace granary::generate::dem
