#pragma once
// Builds structured surface and volume meshes from parametric maps, shared by the cases.

#include <functional>

#include "tools/generate/dem_case.h"

namespace granary::generate {

/// A surface point as a function of two parameters u, v in [0, 1].
using SurfaceMap = std::function<glm::dvec3(double u, double v)>;
/// A volume point as a function of three parameters u, v, w in [0, 1].
using VolumeMap = std::function<glm::dvec3(double u, double v, double w)>;

/// A nu × nv quad4 grid over `map` (nu, nv ≥ 1 cells).
Surface quad_grid(std::string name, int nu, int nv, const SurfaceMap& map);
/// The same grid with each quad split into two tria3.
Surface triangle_grid(std::string name, int nu, int nv, const SurfaceMap& map);
/// A nu × nv × nw hexa8 grid over `map`, nodes ordered as EnSight/VTK hexahedra.
Surface hexa_grid(std::string name, int nu, int nv, int nw, const VolumeMap& map);
/// Appends `b`'s nodes and elements to `a` (same element type).
void append(Surface& a, const Surface& b);

}  // namespace granary::generate
