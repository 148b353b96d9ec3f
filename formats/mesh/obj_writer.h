#pragma once
// Wavefront .obj files of triangle meshes (iso-surfaces for Blender, MeshLab and most CAD):
// text, one `v` line per vertex, `vn` per normal, `f v//vn` per triangle (indices from 1).

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>

namespace granary::mesh {

/// Writes the mesh to `path` atomically. `normals` is empty or holds one per vertex; a triangle
/// naming a vertex that is not there, or a normal count that differs, is a ValueError; I/O
/// failures are IoErrors naming the file. Coordinates are written in the shortest text that
/// reads back as the same float.
void write_obj(const std::filesystem::path& path, std::span<const std::array<float, 3>> vertices,
               std::span<const std::array<float, 3>> normals,
               std::span<const std::array<std::uint32_t, 3>> triangles);

}  // namespace granary::mesh
