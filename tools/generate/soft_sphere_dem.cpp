#include "tools/generate/soft_sphere_dem.h"

#include <fmt/format.h>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/error.h"

namespace granary::generate::dem {
namespace {

// Pairs or spheres per task: large enough that scheduling costs little against the forces.
constexpr std::size_t kGrain = 1024;

// ζ of a linear spring–dashpot whose normal restitution is e.
double damping_ratio(double restitution) {
    const double l = std::log(restitution);
    return -l / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

void check(const Settings& s, const Spheres& b) {
    const std::size_t n = b.position.size();
    if (b.velocity.size() != n || b.angular_velocity.size() != n || b.radius.size() != n) {
        throw ValueError("soft-sphere DEM: the sphere arrays differ in length");
    }
    for (const double r : b.radius) {
        if (!(r > 0.0)) {
            throw ValueError(fmt::format("soft-sphere DEM: sphere radius {} is not positive", r));
        }
    }
    for (const auto* law : {&s.spheres, &s.drum.cylinder, &s.drum.ends}) {
        if (!(law->stiffness > 0.0) || !(law->restitution > 0.0 && law->restitution <= 1.0) ||
            !(law->friction >= 0.0)) {
            throw ValueError("soft-sphere DEM: a contact law needs k_n > 0, 0 < e <= 1, mu >= 0");
        }
    }
    if (!(s.step > 0.0) || !(s.skin > 0.0) || !(s.drum.radius > 0.0) || !(s.drum.length > 0.0)) {
        throw ValueError("soft-sphere DEM: step, skin and drum size must be positive");
    }
}

}  // namespace

double contact_duration(const ContactLaw& law, double mass) {
    const double zeta = damping_ratio(law.restitution);
    return std::numbers::pi / (std::sqrt(law.stiffness / mass) * std::sqrt(1.0 - zeta * zeta));
}

SoftSphereDem::SoftSphereDem(const Settings& settings, Spheres initial)
    : settings_(settings), state_(std::move(initial)) {
    check(settings_, state_);
    sphere_law_ = coefficients(settings_.spheres);
    cylinder_law_ = coefficients(settings_.drum.cylinder);
    end_law_ = coefficients(settings_.drum.ends);
    const std::size_t n = state_.size();
    mass_.resize(n);
    root_mass_.resize(n);
    inverse_mass_.resize(n);
    inverse_inertia_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const double r = state_.radius[i];
        mass_[i] = settings_.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
        root_mass_[i] = std::sqrt(mass_[i]);
        inverse_mass_[i] = 1.0 / mass_[i];
        inverse_inertia_[i] = 1.0 / (0.4 * mass_[i] * r * r);  // solid sphere
    }
    force_.assign(n, glm::dvec3{0.0});
    torque_.assign(n, glm::dvec3{0.0});
    cylinder_spring_.assign(n, glm::dvec3{0.0});
    end_spring_.assign(n, glm::dvec3{0.0});
    built_at_.clear();  // forces a first build
    rebuild_if_needed();
    compute_forces(0.0);
}

SoftSphereDem::Coefficients SoftSphereDem::coefficients(const ContactLaw& law) {
    const double kt = 2.0 / 7.0 * law.stiffness;
    const double twice_zeta = 2.0 * damping_ratio(law.restitution);
    return {law.stiffness, kt, twice_zeta * std::sqrt(law.stiffness), twice_zeta * std::sqrt(kt),
            law.friction};
}

SoftSphereDem::Response SoftSphereDem::respond(const Coefficients& c, const Contact& k,
                                               glm::dvec3& spring, double h) {
    const double vn = glm::dot(k.relative_velocity, k.normal);
    const double root_mass = k.root_mass;
    // No attraction: a fast-separating dashpot may not pull the spheres together.
    const double fn = std::max(c.kn * k.overlap - c.normal_damping * root_mass * vn, 0.0);
    if (fn == 0.0) {
        spring = glm::dvec3{0.0};
        return {glm::dvec3{0.0}, glm::dvec3{0.0}};
    }
    const glm::dvec3 vt = k.relative_velocity - vn * k.normal;
    // The contact turns with the spheres, so the spring is kept in the current tangent plane.
    spring -= glm::dot(spring, k.normal) * k.normal;
    spring += vt * h;
    const double gt = c.tangential_damping * root_mass;
    glm::dvec3 ft = -c.kt * spring - gt * vt;
    const double limit = c.mu * fn;
    const double trial = glm::dot(ft, ft);
    if (trial > limit * limit) {
        // Sliding: the force sits on the Coulomb limit and the spring stretches no further.
        ft *= limit / std::sqrt(trial);
        spring = -(ft + gt * vt) / c.kt;
    }
    return {fn * k.normal, ft};
}

void SoftSphereDem::run(std::int64_t count) {
    for (std::int64_t k = 0; k < count; ++k) {
        step(settings_.step);
        ++steps_;
    }
}

void SoftSphereDem::step(double h) {
    kick(0.5 * h);
    for (std::size_t i = 0; i < state_.size(); ++i) {
        state_.position[i] += h * state_.velocity[i];
    }
    rebuild_if_needed();
    compute_forces(h);
    kick(0.5 * h);
}

void SoftSphereDem::kick(double h) {
    for (std::size_t i = 0; i < state_.size(); ++i) {
        state_.velocity[i] += (h * inverse_mass_[i]) * force_[i];
        state_.angular_velocity[i] += (h * inverse_inertia_[i]) * torque_[i];
    }
}

void SoftSphereDem::rebuild_if_needed() {
    const double half = 0.5 * settings_.skin;
    bool stale = built_at_.size() != state_.size();
    for (std::size_t i = 0; i < state_.size() && !stale; ++i) {
        const glm::dvec3 d = state_.position[i] - built_at_[i];
        stale = glm::dot(d, d) > half * half;
    }
    if (!stale) {
        return;
    }
    const double r = settings_.drum.radius;
    const double margin = 0.1 * r;
    const Box box{{-r - margin, -margin, -r - margin},
                  {r + margin, settings_.drum.length + margin, r + margin}};
    pairs_ = build_pairs(state_.position, state_.radius, settings_.skin, box, pairs_);
    built_at_ = state_.position;
    index_pairs();
    ++rebuilds_;
}

void SoftSphereDem::compute_forces(double h) {
    // Each pair's force is computed once and stored; each sphere then gathers its pairs in list
    // order. No two threads write the same value, so the sums, and the run, are the same bits
    // whatever the thread count.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pairs_.size(), kGrain),
                      [&](const auto& range) {
                          for (std::size_t k = range.begin(); k != range.end(); ++k) {
                              pair_force(k, h);
                          }
                      });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, state_.size(), kGrain),
                      [&](const auto& range) {
                          for (std::size_t i = range.begin(); i != range.end(); ++i) {
                              gather(i);
                              wall_forces(i, h);
                          }
                      });
}

void SoftSphereDem::pair_force(std::size_t k, double h) {
    const auto& x = state_.position;
    const auto& v = state_.velocity;
    const auto& w = state_.angular_velocity;
    const auto& r = state_.radius;
    Pair& p = pairs_[k];
    const auto i = static_cast<std::size_t>(p.i);
    const auto j = static_cast<std::size_t>(p.j);
    const glm::dvec3 d = x[i] - x[j];
    const double sum = r[i] + r[j];
    const double d2 = glm::dot(d, d);
    if (d2 >= sum * sum) {
        p.spring = glm::dvec3{0.0};
        pair_force_[k] = glm::dvec3{0.0};
        pair_arm_[k] = glm::dvec3{0.0};
        return;
    }
    const double distance = std::sqrt(d2);
    const glm::dvec3 n = d / distance;
    // Velocities of the two surface points at the contact.
    const glm::dvec3 vi = v[i] - r[i] * glm::cross(w[i], n);
    const glm::dvec3 vj = v[j] + r[j] * glm::cross(w[j], n);
    if (p.root_mass == 0.0) {
        p.root_mass = std::sqrt(mass_[i] * mass_[j] / (mass_[i] + mass_[j]));
    }
    const auto f = respond(sphere_law_, {sum - distance, n, vi - vj, p.root_mass}, p.spring, h);
    pair_force_[k] = f.normal_force + f.tangential_force;
    // Both spheres feel the torque −r (n × F_t), each with its own radius.
    pair_arm_[k] = glm::cross(n, f.tangential_force);
}

void SoftSphereDem::gather(std::size_t i) {
    glm::dvec3 f{0.0, 0.0, -settings_.gravity * mass_[i]};
    glm::dvec3 arm{0.0};
    const auto begin = static_cast<std::size_t>(incident_start_[i]);
    const auto end = static_cast<std::size_t>(incident_start_[i + 1]);
    for (std::size_t k = begin; k < end; ++k) {
        const auto pair = static_cast<std::size_t>(incident_[k]);
        // The stored force acts on the pair's first sphere; the second feels it reversed.
        f +=
            pairs_[pair].i == static_cast<std::int32_t>(i) ? pair_force_[pair] : -pair_force_[pair];
        arm += pair_arm_[pair];
    }
    force_[i] = f;
    torque_[i] = -state_.radius[i] * arm;
}

void SoftSphereDem::index_pairs() {
    const std::size_t n = state_.size();
    incident_start_.assign(n + 1, 0);
    for (const auto& p : pairs_) {
        ++incident_start_[static_cast<std::size_t>(p.i) + 1];
        ++incident_start_[static_cast<std::size_t>(p.j) + 1];
    }
    for (std::size_t i = 1; i <= n; ++i) {
        incident_start_[i] += incident_start_[i - 1];
    }
    incident_.resize(2 * pairs_.size());
    std::vector<std::int32_t> fill(incident_start_.begin(), incident_start_.end() - 1);
    for (std::size_t k = 0; k < pairs_.size(); ++k) {
        const auto pair = static_cast<std::int32_t>(k);
        incident_[static_cast<std::size_t>(fill[static_cast<std::size_t>(pairs_[k].i)]++)] = pair;
        incident_[static_cast<std::size_t>(fill[static_cast<std::size_t>(pairs_[k].j)]++)] = pair;
    }
    pair_force_.resize(pairs_.size());
    pair_arm_.resize(pairs_.size());
}

void SoftSphereDem::wall_forces(std::size_t i, double h) {
    const glm::dvec3 p = state_.position[i];
    const double r = state_.radius[i];
    const auto& drum = settings_.drum;
    const double rho = std::sqrt(p.x * p.x + p.z * p.z);
    if (rho + r > drum.radius && rho > 0.0) {
        const glm::dvec3 inward{-p.x / rho, 0.0, -p.z / rho};
        add_wall_contact(i, cylinder_law_, rho + r - drum.radius, inward, cylinder_spring_[i], h);
    } else {
        cylinder_spring_[i] = glm::dvec3{0.0};
    }
    if (p.y < r) {
        add_wall_contact(i, end_law_, r - p.y, {0.0, 1.0, 0.0}, end_spring_[i], h);
    } else if (p.y + r > drum.length) {
        add_wall_contact(i, end_law_, p.y + r - drum.length, {0.0, -1.0, 0.0}, end_spring_[i], h);
    } else {
        end_spring_[i] = glm::dvec3{0.0};
    }
}

void SoftSphereDem::add_wall_contact(std::size_t i, const Coefficients& c, double overlap,
                                     const glm::dvec3& normal, glm::dvec3& spring, double h) {
    const double r = state_.radius[i];
    const glm::dvec3 point = state_.position[i] - r * normal;
    // Every wall turns with the drum: its velocity at the contact point is Ω × point.
    const double omega = settings_.drum.angular_velocity;
    const glm::dvec3 wall_velocity{omega * point.z, 0.0, -omega * point.x};
    const glm::dvec3 surface_velocity =
        state_.velocity[i] - r * glm::cross(state_.angular_velocity[i], normal);
    const auto f =
        respond(c, {overlap, normal, surface_velocity - wall_velocity, root_mass_[i]}, spring, h);
    force_[i] += f.normal_force + f.tangential_force;
    torque_[i] -= r * glm::cross(normal, f.tangential_force);
}

double SoftSphereDem::kinetic_energy() const {
    double e = 0.0;
    for (std::size_t i = 0; i < state_.size(); ++i) {
        const double inertia = 0.4 * mass_[i] * state_.radius[i] * state_.radius[i];
        e += 0.5 * mass_[i] * glm::dot(state_.velocity[i], state_.velocity[i]) +
             0.5 * inertia * glm::dot(state_.angular_velocity[i], state_.angular_velocity[i]);
    }
    return e;
}

}  // namespace granary::generate::dem
