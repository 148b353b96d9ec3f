#pragma once
// One-call .vtp writers for data already in memory: particles as vertices, and triangle
// surfaces (mixer walls, chutes) as polygons with optional point and cell data.

#include <cstdint>
#include <filesystem>
#include <ranges>
#include <span>
#include <string>
#include <vector>

#include "formats/vtk_xml/value_type.h"

namespace granary::vtk_xml {

/// A named, typed view of values in memory; the caller keeps the values alive.
struct NamedArray {
    ArraySpec spec;
    const void* data = nullptr;
    /// Values, not tuples: tuples x components.
    std::size_t value_count = 0;

    /// A view of `values` (any contiguous range: vector, span, array) with its type deduced.
    template <std::ranges::contiguous_range R>
    static NamedArray of(std::string name, const R& values, int components = 1) {
        using T = std::ranges::range_value_t<R>;
        return {{std::move(name), value_type_of<T>(), components},
                std::ranges::data(values),
                std::ranges::size(values)};
    }
};

/// Writes points x y z ... as one vertex cell each, with point data; throws ValueError if an
/// array's length does not match the points, IoError on I/O. The file appears atomically.
void write_points_vtp(const std::filesystem::path& path, std::span<const float> xyz,
                      const std::vector<NamedArray>& point_data = {});
void write_points_vtp(const std::filesystem::path& path, std::span<const double> xyz,
                      const std::vector<NamedArray>& point_data = {});

/// Writes a triangle mesh: points x y z ..., three point indices per triangle, point data
/// (one tuple per point) and cell data (one tuple per triangle). Out-of-range indices and
/// mismatched lengths are ValueErrors.
void write_triangles_vtp(const std::filesystem::path& path, std::span<const float> xyz,
                         std::span<const std::int64_t> triangles,
                         const std::vector<NamedArray>& point_data = {},
                         const std::vector<NamedArray>& cell_data = {});
void write_triangles_vtp(const std::filesystem::path& path, std::span<const float> xyz,
                         std::span<const std::uint32_t> triangles,
                         const std::vector<NamedArray>& point_data = {},
                         const std::vector<NamedArray>& cell_data = {});
void write_triangles_vtp(const std::filesystem::path& path, std::span<const double> xyz,
                         std::span<const std::int64_t> triangles,
                         const std::vector<NamedArray>& point_data = {},
                         const std::vector<NamedArray>& cell_data = {});
void write_triangles_vtp(const std::filesystem::path& path, std::span<const double> xyz,
                         std::span<const std::uint32_t> triangles,
                         const std::vector<NamedArray>& point_data = {},
                         const std::vector<NamedArray>& cell_data = {});

}  // namespace granary::vtk_xml
