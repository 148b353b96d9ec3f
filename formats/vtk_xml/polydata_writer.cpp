#include "formats/vtk_xml/polydata_writer.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/error.h"

namespace fs = std::filesystem;

namespace granary::vtk_xml {
namespace {

// Per spool; a file with a dozen arrays holds a few MiB of buffers whatever its size.
constexpr std::size_t kSpoolBuffer = std::size_t{256} << 10;

std::vector<ArraySpec> checked_specs(std::vector<ArraySpec> specs, const fs::path& path) {
    std::set<std::string> names;
    for (const auto& spec : specs) {
        if (spec.name.empty()) {
            throw ValueError(fmt::format("a point-data array of '{}' has no name", path.string()));
        }
        if (!names.insert(spec.name).second) {
            throw ValueError(fmt::format("point-data array '{}' of '{}' is declared twice",
                                         spec.name, path.string()));
        }
        if (spec.components < 1) {
            throw ValueError(fmt::format("point-data array '{}' of '{}' has {} components",
                                         spec.name, path.string(), spec.components));
        }
    }
    return specs;
}

ValueType checked_point_type(ValueType type, const fs::path& path) {
    if (type != ValueType::float32 && type != ValueType::float64) {
        throw ValueError(fmt::format("points of '{}' must be Float32 or Float64, not {}",
                                     path.string(), vtk_name(type)));
    }
    return type;
}

std::string spool_tag(std::size_t index) {
    return fmt::format("array{}", index);
}

}  // namespace

PolyDataStreamWriter::PolyDataStreamWriter(fs::path path, Cells cells, ValueType point_type,
                                           std::vector<ArraySpec> point_data)
    : path_(std::move(path)),
      cells_(cells),
      point_type_(checked_point_type(point_type, path_)),
      specs_(checked_specs(std::move(point_data), path_)),
      values_(specs_.size(), 0),
      points_(path_, "points", kSpoolBuffer) {
    spools_.reserve(specs_.size());
    for (std::size_t i = 0; i < specs_.size(); ++i) {
        spools_.emplace_back(path_, spool_tag(i), kSpoolBuffer);
    }
    if (cells_ == Cells::lines) {
        line_offsets_.emplace(path_, "lines", kSpoolBuffer);
    }
}

void PolyDataStreamWriter::require_open(const char* what) const {
    if (state_ != State::open) {
        throw ValueError(fmt::format("cannot {} '{}': the writer is {}", what, path_.string(),
                                     state_ == State::finished ? "finished" : "broken"));
    }
}

void PolyDataStreamWriter::append_points(std::span<const float> xyz) {
    append_coordinates(ValueType::float32, xyz.data(), xyz.size());
}

void PolyDataStreamWriter::append_points(std::span<const double> xyz) {
    append_coordinates(ValueType::float64, xyz.data(), xyz.size());
}

void PolyDataStreamWriter::append_coordinates(ValueType type, const void* data, std::size_t count) {
    require_open("append points to");
    if (type != point_type_) {
        throw ValueError(fmt::format("points of '{}' are {}, given {}", path_.string(),
                                     vtk_name(point_type_), vtk_name(type)));
    }
    points_.write(data, count * size_of(type));
    point_values_ += count;
}

void PolyDataStreamWriter::append_raw(std::size_t array_index, ValueType type, const void* data,
                                      std::size_t count) {
    require_open("append point data to");
    if (array_index >= specs_.size()) {
        throw ValueError(fmt::format("point-data array {} of '{}' does not exist ({} declared)",
                                     array_index, path_.string(), specs_.size()));
    }
    const ArraySpec& spec = specs_[array_index];
    if (type != spec.type) {
        throw ValueError(fmt::format("point-data array '{}' of '{}' is {}, given {}", spec.name,
                                     path_.string(), vtk_name(spec.type), vtk_name(type)));
    }
    spools_[array_index].write(data, count * size_of(type));
    values_[array_index] += count;
}

void PolyDataStreamWriter::append_line(std::uint64_t point_count) {
    require_open("append a line to");
    if (cells_ != Cells::lines) {
        throw ValueError(fmt::format("'{}' was opened for vertices, not lines", path_.string()));
    }
    if (point_count == 0) {
        throw ValueError(fmt::format("line {} of '{}' has no points", line_count_, path_.string()));
    }
    line_points_ += point_count;
    const auto end = static_cast<std::int64_t>(line_points_);
    line_offsets_->write(&end, sizeof end);
    ++line_count_;
}

void PolyDataStreamWriter::add_field_data(std::string name, std::vector<double> values) {
    require_open("add field data to");
    // Checked here, not at finish(), so the mistake surfaces where it is made.
    if (!std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); })) {
        throw ValueError(fmt::format("field data '{}' of '{}' holds a value that is not finite",
                                     name, path_.string()));
    }
    for (const auto& field : field_data_) {
        if (field.name == name) {
            throw ValueError(
                fmt::format("field data '{}' of '{}' is given twice", name, path_.string()));
        }
    }
    field_data_.push_back({std::move(name), std::move(values)});
}

void PolyDataStreamWriter::set_time(double time) {
    add_field_data("TimeValue", {time});
}

void PolyDataStreamWriter::check_totals() const {
    if (point_values_ % 3 != 0) {
        throw ValueError(fmt::format("'{}' was given {} coordinates, not a whole number of points",
                                     path_.string(), point_values_));
    }
    const std::uint64_t points = point_count();
    for (std::size_t i = 0; i < specs_.size(); ++i) {
        const std::uint64_t expected = points * static_cast<std::uint64_t>(specs_[i].components);
        if (values_[i] != expected) {
            throw ValueError(fmt::format(
                "point-data array '{}' of '{}' has {} values, expected {} ({} points x {} "
                "components)",
                specs_[i].name, path_.string(), values_[i], expected, points,
                specs_[i].components));
        }
    }
    if (cells_ == Cells::lines && line_points_ != points) {
        throw ValueError(fmt::format("the {} lines of '{}' cover {} points, but {} were appended",
                                     line_count_, path_.string(), line_points_, points));
    }
}

void PolyDataStreamWriter::finish() {
    require_open("finish");
    // Checked before anything is closed, so a caller may still append what is missing.
    check_totals();
    state_ = State::failed;

    const std::uint64_t points = point_count();
    std::vector<AppendedArray> arrays;
    for (std::size_t i = 0; i < specs_.size(); ++i) {
        spools_[i].close();
        const StagedFile& spool = spools_[i];
        arrays.push_back({Section::point_data, specs_[i], values_[i],
                          [&spool](StagedFile& out) { spool.copy_to(out); }});
    }
    points_.close();
    arrays.push_back(
        {Section::points, {"Points", point_type_, 3}, point_values_, [this](StagedFile& out) {
             points_.copy_to(out);
         }});
    // Both cell kinds visit every point once, in order: connectivity is 0, 1, 2, ...
    const Section cell_section = cells_ == Cells::lines ? Section::lines : Section::verts;
    arrays.push_back(
        {cell_section, {"connectivity", ValueType::int64, 1}, points, [points](StagedFile& out) {
             write_int64_sequence(out, 0, 1, points);
         }});
    PieceCounts counts{.points = points};
    if (cells_ == Cells::lines) {
        line_offsets_->close();
        arrays.push_back({Section::lines,
                          {"offsets", ValueType::int64, 1},
                          line_count_,
                          [this](StagedFile& out) { line_offsets_->copy_to(out); }});
        counts.lines = line_count_;
    } else {
        arrays.push_back(
            {Section::verts, {"offsets", ValueType::int64, 1}, points, [points](StagedFile& out) {
                 write_int64_sequence(out, 1, 1, points);
             }});
        counts.verts = points;
    }
    write_polydata_document(path_, counts, field_data_, arrays);

    state_ = State::finished;
    spools_.clear();
    points_.discard();
    line_offsets_.reset();
}

}  // namespace granary::vtk_xml
