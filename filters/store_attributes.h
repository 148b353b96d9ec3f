#pragma once
// A store's attributes by what they mean, found by the names solvers and exporters use
// (converters/attribute_roles.h: velocity, vel, v; radius, r; diameter, d; …; VTK's "_n" suffix
// allowed: LIGGGHTS through vtkEnSightWriter writes radius_n, velocity_n), for every filter
// that needs particle radii, velocities or kinds.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "converters/attribute_roles.h"
#include "formats/store/store_reader.h"

namespace granary::filters {

/// The first attribute (after position) playing `role`, in manifest order.
std::optional<std::string> attribute_with_role(const store::Store& store,
                                               convert::AttributeRole role);

struct SizeAttribute {
    std::string name;
    bool is_diameter = false;  ///< the attribute holds diameters: halve it
};

/// The store's radius attribute, else its diameter attribute; nullopt when it has neither.
std::optional<SizeAttribute> size_attribute(const store::Store& store);

/// Radii from the values of `size` (halved for a diameter), into `out`.
void radii_from(const SizeAttribute& size, std::span<const float> values, std::vector<float>& out);

}  // namespace granary::filters
