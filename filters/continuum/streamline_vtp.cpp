#include "filters/continuum/streamline_vtp.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <set>

#include "core/error.h"
#include "formats/vtk_xml/polydata_document.h"

namespace granary::filters {
namespace {

using vtk_xml::AppendedArray;
using vtk_xml::Section;

// The per-point and per-line arrays, gathered in the order the file holds them.
struct Columns {
    std::vector<float> xyz;
    std::vector<float> vectors;
    std::vector<float> speed;
    std::vector<double> time;
    std::vector<std::int64_t> connectivity;
    std::vector<std::int64_t> offsets;
    std::vector<std::int32_t> reasons;
    std::vector<std::int32_t> seeds;
};

Columns gather(const std::vector<Streamline>& lines) {
    Columns c;
    std::size_t points = 0;
    for (const auto& line : lines) {
        points += line.points.size();
    }
    c.xyz.reserve(3 * points);
    c.vectors.reserve(3 * points);
    c.speed.reserve(points);
    c.time.reserve(points);
    c.connectivity.reserve(points);
    std::int64_t next = 0;
    for (const auto& line : lines) {
        for (std::size_t p = 0; p < line.points.size(); ++p) {
            const auto& v = line.vectors[p];
            for (int a = 0; a < 3; ++a) {
                c.xyz.push_back(static_cast<float>(line.points[p][a]));
                c.vectors.push_back(v[a]);
            }
            c.speed.push_back(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]));
            c.time.push_back(line.time[p]);
            c.connectivity.push_back(next++);
        }
        c.offsets.push_back(next);
        c.reasons.push_back(static_cast<std::int32_t>(line.reason));
        c.seeds.push_back(static_cast<std::int32_t>(line.seed));
    }
    return c;
}

template <typename T>
AppendedArray memory_array(Section section, std::string name, int components,
                           const std::vector<T>& values) {
    const std::size_t bytes = values.size() * sizeof(T);
    return {{section, {std::move(name), vtk_xml::value_type_of<T>(), components}, values.size()},
            [data = values.data(), bytes](StagedFile& out) { out.write(data, bytes); }};
}

void check_fields(const std::filesystem::path& path, const std::string& vector_name,
                  const std::vector<SampledField>& fields, std::size_t points) {
    const auto fixed = streamline_array_names(vector_name);
    std::set<std::string> names(fixed.begin(), fixed.end());
    for (const auto& f : fields) {
        if (f.name.empty() || !names.insert(f.name).second) {
            throw ValueError(
                fmt::format("'{}': sampled field '{}' has no name or repeats an "
                            "array name",
                            path.string(), f.name));
        }
        if (f.values.size() != points) {
            throw ValueError(fmt::format("'{}': sampled field '{}' has {} values for {} points",
                                         path.string(), f.name, f.values.size(), points));
        }
    }
}

}  // namespace

std::vector<std::string> streamline_array_names(const std::string& vector_name) {
    return {vector_name, "speed", "IntegrationTime"};
}

void write_streamlines_vtp(const std::filesystem::path& path, const std::vector<Streamline>& lines,
                           const std::string& vector_name,
                           const std::vector<SampledField>& fields) {
    const Columns c = gather(lines);
    const std::size_t points = c.time.size();
    check_fields(path, vector_name, fields, points);
    std::vector<AppendedArray> arrays;
    arrays.push_back(memory_array(Section::point_data, vector_name, 3, c.vectors));
    arrays.push_back(memory_array(Section::point_data, "speed", 1, c.speed));
    arrays.push_back(memory_array(Section::point_data, "IntegrationTime", 1, c.time));
    for (const auto& f : fields) {
        arrays.push_back(memory_array(Section::point_data, f.name, 1, f.values));
    }
    arrays.push_back(memory_array(Section::cell_data, "ReasonForTermination", 1, c.reasons));
    arrays.push_back(memory_array(Section::cell_data, "SeedIds", 1, c.seeds));
    arrays.push_back(memory_array(Section::points, "Points", 3, c.xyz));
    arrays.push_back(memory_array(Section::lines, "connectivity", 1, c.connectivity));
    arrays.push_back(memory_array(Section::lines, "offsets", 1, c.offsets));
    vtk_xml::write_polydata_document(path, {.points = points, .lines = lines.size()}, {}, arrays);
}

}  // namespace granary::filters
