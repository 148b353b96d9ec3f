#include "formats/vtk_xml/polydata_files.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <set>

#include "core/error.h"
#include "formats/vtk_xml/polydata_document.h"

namespace fs = std::filesystem;

namespace granary::vtk_xml {
namespace {

// Coordinates of either precision, seen as bytes.
struct Coordinates {
    ValueType type;
    const void* data;
    std::size_t value_count;
};

std::uint64_t point_count(const fs::path& path, const Coordinates& xyz) {
    if (xyz.value_count % 3 != 0) {
        throw ValueError(fmt::format("'{}' was given {} coordinates, not a whole number of points",
                                     path.string(), xyz.value_count));
    }
    return xyz.value_count / 3;
}

AppendedArray memory_array(Section section, ArraySpec spec, const void* data,
                           std::size_t value_count) {
    const std::size_t bytes = value_count * size_of(spec.type);
    return {{section, std::move(spec), value_count},
            [data, bytes](StagedFile& out) { out.write(data, bytes); }};
}

// Appends `arrays` after checking each holds one tuple per element.
void add_attributes(std::vector<AppendedArray>& out, Section section, const char* kind,
                    const std::vector<NamedArray>& arrays, std::uint64_t elements,
                    const char* element_name, const fs::path& path) {
    std::set<std::string> names;
    for (const auto& array : arrays) {
        if (array.spec.name.empty() || array.spec.components < 1) {
            throw ValueError(fmt::format("a {} array of '{}' has no name or {} components", kind,
                                         path.string(), array.spec.components));
        }
        if (!names.insert(array.spec.name).second) {
            throw ValueError(fmt::format("{} array '{}' of '{}' is given twice", kind,
                                         array.spec.name, path.string()));
        }
        const std::uint64_t expected = elements * static_cast<std::uint64_t>(array.spec.components);
        if (array.value_count != expected) {
            throw ValueError(fmt::format(
                "{} array '{}' of '{}' has {} values, expected {} ({} {} x {} components)", kind,
                array.spec.name, path.string(), array.value_count, expected, elements, element_name,
                array.spec.components));
        }
        out.push_back(memory_array(section, array.spec, array.data, array.value_count));
    }
}

void write_points(const fs::path& path, const Coordinates& xyz,
                  const std::vector<NamedArray>& point_data) {
    const std::uint64_t points = point_count(path, xyz);
    std::vector<AppendedArray> arrays;
    add_attributes(arrays, Section::point_data, "point-data", point_data, points, "points", path);
    arrays.push_back(
        memory_array(Section::points, {"Points", xyz.type, 3}, xyz.data, xyz.value_count));
    arrays.push_back({{Section::verts, {"connectivity", ValueType::int64, 1}, points},
                      [points](StagedFile& out) { write_int64_sequence(out, 0, 1, points); }});
    arrays.push_back({{Section::verts, {"offsets", ValueType::int64, 1}, points},
                      [points](StagedFile& out) { write_int64_sequence(out, 1, 1, points); }});
    write_polydata_document(path, {.points = points, .verts = points}, {}, arrays);
}

template <typename Index>
void write_triangles(const fs::path& path, const Coordinates& xyz, std::span<const Index> triangles,
                     const std::vector<NamedArray>& point_data,
                     const std::vector<NamedArray>& cell_data) {
    const std::uint64_t points = point_count(path, xyz);
    if (triangles.size() % 3 != 0) {
        throw ValueError(fmt::format("'{}' was given {} triangle corners, not a multiple of 3",
                                     path.string(), triangles.size()));
    }
    const std::uint64_t count = triangles.size() / 3;
    for (std::size_t i = 0; i < triangles.size(); ++i) {
        const Index index = triangles[i];
        // Compared as signed 64-bit so that negative Int64 indices are caught too.
        if (static_cast<std::int64_t>(index) < 0 || static_cast<std::uint64_t>(index) >= points) {
            throw ValueError(fmt::format("triangle {} of '{}' uses point {}, but there are {}",
                                         i / 3, path.string(), static_cast<std::int64_t>(index),
                                         points));
        }
    }
    std::vector<AppendedArray> arrays;
    add_attributes(arrays, Section::point_data, "point-data", point_data, points, "points", path);
    add_attributes(arrays, Section::cell_data, "cell-data", cell_data, count, "triangles", path);
    arrays.push_back(
        memory_array(Section::points, {"Points", xyz.type, 3}, xyz.data, xyz.value_count));
    arrays.push_back(
        {{Section::polys, {"connectivity", ValueType::int64, 1}, triangles.size()},
         [triangles](StagedFile& out) {
             // Converted in pieces, so no Int64 copy of the mesh is made.
             std::array<std::int64_t, 8192> chunk{};
             for (std::size_t start = 0; start < triangles.size(); start += chunk.size()) {
                 const std::size_t n = std::min(chunk.size(), triangles.size() - start);
                 std::copy_n(triangles.begin() + static_cast<std::ptrdiff_t>(start), n,
                             chunk.begin());
                 out.write(chunk.data(), n * sizeof(std::int64_t));
             }
         }});
    arrays.push_back({{Section::polys, {"offsets", ValueType::int64, 1}, count},
                      [count](StagedFile& out) { write_int64_sequence(out, 3, 3, count); }});
    write_polydata_document(path, {.points = points, .polys = count}, {}, arrays);
}

Coordinates coordinates(std::span<const float> xyz) {
    return {ValueType::float32, xyz.data(), xyz.size()};
}
Coordinates coordinates(std::span<const double> xyz) {
    return {ValueType::float64, xyz.data(), xyz.size()};
}

}  // namespace

void write_points_vtp(const fs::path& path, std::span<const float> xyz,
                      const std::vector<NamedArray>& point_data) {
    write_points(path, coordinates(xyz), point_data);
}

void write_points_vtp(const fs::path& path, std::span<const double> xyz,
                      const std::vector<NamedArray>& point_data) {
    write_points(path, coordinates(xyz), point_data);
}

void write_triangles_vtp(const fs::path& path, std::span<const float> xyz,
                         std::span<const std::int64_t> triangles,
                         const std::vector<NamedArray>& point_data,
                         const std::vector<NamedArray>& cell_data) {
    write_triangles(path, coordinates(xyz), triangles, point_data, cell_data);
}

void write_triangles_vtp(const fs::path& path, std::span<const float> xyz,
                         std::span<const std::uint32_t> triangles,
                         const std::vector<NamedArray>& point_data,
                         const std::vector<NamedArray>& cell_data) {
    write_triangles(path, coordinates(xyz), triangles, point_data, cell_data);
}

void write_triangles_vtp(const fs::path& path, std::span<const double> xyz,
                         std::span<const std::int64_t> triangles,
                         const std::vector<NamedArray>& point_data,
                         const std::vector<NamedArray>& cell_data) {
    write_triangles(path, coordinates(xyz), triangles, point_data, cell_data);
}

void write_triangles_vtp(const fs::path& path, std::span<const double> xyz,
                         std::span<const std::uint32_t> triangles,
                         const std::vector<NamedArray>& point_data,
                         const std::vector<NamedArray>& cell_data) {
    write_triangles(path, coordinates(xyz), triangles, point_data, cell_data);
}

}  // namespace granary::vtk_xml
