#include "filters/continuum/cg_channels.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/huge_pages.h"

namespace granary::continuum::detail {
namespace {

constexpr std::array<std::array<int, 2>, 6> kStressAxes{
    {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}}};

bool needs_velocity(Field f) {
    return f == Field::momentum || f == Field::velocity || f == Field::granular_temperature ||
           f == Field::kinetic_stress || f == Field::kinetic_pressure;
}

int take(int& count, int n) {
    const int first = count;
    count += n;
    return first;
}

void require_velocity(const CgParticles& particles) {
    if (particles.velocity.size() != 3 * particles.count()) {
        throw ValueError(
            "momentum, velocity, granular_temperature and kinetic stress need a "
            "'velocity' attribute, which the particles do not have");
    }
}

std::size_t find_attribute(const CgParticles& particles, const std::string& name) {
    std::vector<std::string> names;
    for (std::size_t a = 0; a < particles.attributes.size(); ++a) {
        if (particles.attributes[a].name == name) {
            return a;
        }
        names.push_back(particles.attributes[a].name);
    }
    throw ValueError(
        fmt::format("mean:{}: no attribute '{}'; the particles have: {}", name, name,
                    names.empty() ? "none" : fmt::format("{}", fmt::join(names, ", "))));
}

bool needs_mass(const std::vector<FieldRequest>& fields) {
    return std::any_of(fields.begin(), fields.end(), [](const FieldRequest& f) {
        return needs_velocity(f.field) || f.field == Field::mean_attribute ||
               f.field == Field::angular_velocity || f.field == Field::density;
    });
}

}  // namespace

ChannelLayout plan_channels(const std::vector<FieldRequest>& fields, const CgParticles& particles) {
    ChannelLayout l;
    const bool mass = needs_mass(fields);
    bool velocity = false;
    bool stress = false;
    bool energy = false;
    for (const auto& f : fields) {
        velocity = velocity || needs_velocity(f.field);
        stress = stress || f.field == Field::kinetic_stress;
        energy =
            energy || f.field == Field::granular_temperature || f.field == Field::kinetic_pressure;
        if (f.field == Field::number_density && l.number == ChannelLayout::kNone) {
            l.number = take(l.count, 1);
        } else if (f.field == Field::solid_fraction && l.volume == ChannelLayout::kNone &&
                   l.volume_per_mass == 0.0) {
            if (mass && particles.grain_density > 0.0) {
                l.volume_per_mass = 1.0 / particles.grain_density;  // from the mass channel
            } else {
                l.volume = take(l.count, 1);
            }
        } else if (f.field == Field::angular_velocity && l.spin == ChannelLayout::kNone) {
            if (particles.angular_velocity.size() != 3 * particles.count()) {
                throw ValueError(
                    "angular_velocity needs an 'angular_velocity' attribute, which "
                    "the particles do not have");
            }
            l.spin = take(l.count, 3);
        } else if (f.field == Field::mean_attribute) {
            const auto a = find_attribute(particles, f.attribute);
            const int components = particles.attributes[a].components;
            if (components != 1 && components != 3) {
                throw ValueError(
                    fmt::format("mean:{}: '{}' has {} components; a mean grid is "
                                "of a scalar or a vector attribute",
                                f.attribute, f.attribute, components));
            }
            l.means.push_back({take(l.count, components), components, a});
        }
    }
    if (mass) {
        l.mass = take(l.count, 1);
    }
    if (velocity) {
        require_velocity(particles);
        l.momentum = take(l.count, 3);
    }
    if (stress) {
        l.second_moment = take(l.count, 6);
    } else if (energy) {
        l.energy = take(l.count, 1);
    }
    if (l.count > ChannelLayout::kMaxChannels) {
        throw ValueError(fmt::format("these fields need {} sums per voxel; at most {}", l.count,
                                     ChannelLayout::kMaxChannels));
    }
    return l;
}

void channel_row(const ChannelLayout& l, const CgParticles& p, std::size_t i, double* out) {
    const double m = p.mass[i];
    const double r = p.radius[i];
    if (l.number >= 0) {
        out[l.number] = 1.0;
    }
    if (l.mass >= 0) {
        out[l.mass] = m;
    }
    if (l.volume >= 0) {
        out[l.volume] = 4.0 / 3.0 * std::numbers::pi * r * r * r;
    }
    if (l.momentum >= 0) {
        const float* v = &p.velocity[3 * i];
        for (int a = 0; a < 3; ++a) {
            out[l.momentum + a] = m * v[a];
        }
        if (l.energy >= 0) {
            out[l.energy] = m * (double{v[0]} * v[0] + double{v[1]} * v[1] + double{v[2]} * v[2]);
        }
        for (int s = 0; l.second_moment >= 0 && s < 6; ++s) {
            out[l.second_moment + s] = m * v[kStressAxes[s][0]] * v[kStressAxes[s][1]];
        }
    }
    if (l.spin >= 0) {
        for (int a = 0; a < 3; ++a) {
            out[l.spin + a] = m * p.angular_velocity[3 * i + a];
        }
    }
    for (const auto& mean : l.means) {
        const auto& attr = p.attributes[mean.attribute];
        for (int c = 0; c < mean.components; ++c) {
            out[mean.first + c] = m * attr.values[i * mean.components + c];
        }
    }
}

std::vector<grid::VoxelGrid> make_grids(const std::vector<FieldRequest>& fields,
                                        const CgParticles& particles, std::size_t leaves) {
    std::vector<grid::VoxelGrid> out;
    const auto add = [&](std::string name, int components) {
        out.push_back(
            {.name = std::move(name), .components = components, .topology = nullptr, .values = {}});
        assign_large(out.back().values, leaves * grid::kLeafVoxels * components, 0.0f);
    };
    const auto names = grid_names(fields);
    std::size_t next = 0;
    for (const auto& f : fields) {
        int components = 1;
        if (f.field == Field::momentum || f.field == Field::velocity ||
            f.field == Field::angular_velocity) {
            components = 3;
        } else if (f.field == Field::mean_attribute) {
            components = particles.attributes[find_attribute(particles, f.attribute)].components;
        }
        const int grids = f.field == Field::kinetic_stress ? 6 : 1;
        for (int g = 0; g < grids; ++g) {
            add(names[next++], components);
        }
    }
    return out;
}

namespace {

// The fluctuation sums about the local mean velocity: Σ m v′_a v′_b φ = S_ab − p_a p_b / ρ.
double fluctuation(const double* sums, const ChannelLayout& l, int s) {
    const double rho = sums[l.mass];
    const double* p = sums + l.momentum;
    const int a = kStressAxes[s][0];
    const int b = kStressAxes[s][1];
    return rho > 0.0 ? sums[l.second_moment + s] - p[a] * p[b] / rho : 0.0;
}

// Σ m |v′|² φ = Σ m |v|² φ − |p|² / ρ, never below 0 (it is a sum of squares; rounding aside).
double fluctuation_energy(const double* sums, const ChannelLayout& l) {
    const double rho = sums[l.mass];
    if (!(rho > 0.0)) {
        return 0.0;
    }
    const double* p = sums + l.momentum;
    const double e = l.second_moment >= 0 ? sums[l.second_moment] + sums[l.second_moment + 1] +
                                                sums[l.second_moment + 2]
                                          : sums[l.energy];
    return std::max(0.0, e - (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) / rho);
}

void put_ratio(grid::VoxelGrid& g, std::size_t voxel, const double* sums, int first, int n,
               double rho) {
    for (int c = 0; c < n; ++c) {
        g.values[voxel * n + c] = rho > 0.0 ? static_cast<float>(sums[first + c] / rho) : 0.0f;
    }
}

}  // namespace

void finish_voxel(const std::vector<FieldRequest>& fields, const ChannelLayout& l,
                  const double* sums, std::size_t voxel, std::vector<grid::VoxelGrid>& grids) {
    std::size_t g = 0;
    std::size_t mean = 0;
    const double rho = l.mass >= 0 ? sums[l.mass] : 0.0;
    for (const auto& f : fields) {
        auto& out = grids[g];
        switch (f.field) {
            case Field::number_density:
                out.values[voxel] = static_cast<float>(sums[l.number]);
                break;
            case Field::density:
                out.values[voxel] = static_cast<float>(rho);
                break;
            case Field::solid_fraction:
                out.values[voxel] =
                    static_cast<float>(l.volume >= 0 ? sums[l.volume] : rho * l.volume_per_mass);
                break;
            case Field::momentum:
                for (int a = 0; a < 3; ++a) {
                    out.values[voxel * 3 + a] = static_cast<float>(sums[l.momentum + a]);
                }
                break;
            case Field::velocity:
                put_ratio(out, voxel, sums, l.momentum, 3, rho);
                break;
            case Field::angular_velocity:
                put_ratio(out, voxel, sums, l.spin, 3, rho);
                break;
            case Field::granular_temperature:
                out.values[voxel] =
                    rho > 0.0 ? static_cast<float>(fluctuation_energy(sums, l) / (3.0 * rho))
                              : 0.0f;
                break;
            case Field::kinetic_pressure:
                out.values[voxel] = static_cast<float>(fluctuation_energy(sums, l) / 3.0);
                break;
            case Field::kinetic_stress:
                for (int s = 0; s < 6; ++s) {
                    grids[g + s].values[voxel] = static_cast<float>(fluctuation(sums, l, s));
                }
                g += 5;
                break;
            case Field::mean_attribute: {
                const auto& m = l.means[mean++];
                put_ratio(out, voxel, sums, m.first, m.components, rho);
                break;
            }
        }
        ++g;
    }
}

}  // namespace granary::continuum::detail
