#pragma once
// What a particle variable means, found from its name, for the tracker (--ids track) and the
// filters (filters/store_attributes.h): solvers and exporters spell the same quantity
// differently ("velocity", "vel", "v", VTK's "velocity_n").

#include <optional>
#include <string_view>

namespace granary::convert {

/// The quantities the tracker uses.
enum class AttributeRole { velocity, radius, diameter, angular_velocity, kind, mass };

/// The role `name` plays, case-insensitive, a VTK "_n" / "_c" suffix allowed: velocity {velocity,
/// vel, v}, radius {radius, r}, diameter {diameter, d}, angular velocity {angular_velocity,
/// angularvelocity, omega}, kind {type, material, mat}, mass {mass, m}; nothing for other names.
[[nodiscard]] std::optional<AttributeRole> attribute_role(std::string_view name);

/// Whether `name` looks like a particle ID (id, id_n, particle_id, atom_id; case-insensitive).
[[nodiscard]] bool id_like_name(std::string_view name);

}  // namespace granary::convert
