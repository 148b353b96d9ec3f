#include "formats/vtk_xml/polydata_writer.h"

#include <fmt/format.h>

#include <limits>
#include <set>

#include "core/error.h"

namespace fs = std::filesystem;

namespace granary::vtk_xml {
namespace {

// Per array; a file with a dozen arrays holds a few MiB of buffers whatever its size, and
// pieces this large keep the number of writes small.
constexpr std::size_t kStreamBuffer = std::size_t{256} << 10;
// Every this many bytes appended, the disk is asked to start on what is written: finish()'s
// fsync then waits only for the last few MB instead of the whole file.
constexpr std::uint64_t kWritebackBytes = std::uint64_t{8} << 20;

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

// The file's arrays in entry order: point data, Points, then the cells' connectivity and
// offsets. Both cell kinds visit every point once, in order, so connectivity is 0, 1, 2, ...
// and as long as the points; vertex offsets are 1, 2, 3, ...; line offsets (one per line, the
// running total of the line sizes: exactly VTK's "offsets") are counted by finish().
std::vector<ArrayEntry> file_entries(const std::vector<ArraySpec>& specs, Cells cells,
                                     ValueType point_type, std::uint64_t points) {
    std::vector<ArrayEntry> entries;
    entries.reserve(specs.size() + 3);
    for (const auto& spec : specs) {
        entries.push_back(
            {Section::point_data, spec, points * static_cast<std::uint64_t>(spec.components)});
    }
    entries.push_back({Section::points, {"Points", point_type, 3}, 3 * points});
    const Section section = cells == Cells::lines ? Section::lines : Section::verts;
    entries.push_back({section, {"connectivity", ValueType::int64, 1}, points});
    entries.push_back(
        {section, {"offsets", ValueType::int64, 1}, cells == Cells::lines ? 0 : points});
    return entries;
}

}  // namespace

PolyDataStreamWriter::PolyDataStreamWriter(fs::path path, Cells cells, ValueType point_type,
                                           std::vector<ArraySpec> point_data,
                                           std::uint64_t point_count)
    : path_(std::move(path)),
      cells_(cells),
      point_type_(checked_point_type(point_type, path_)),
      specs_(checked_specs(std::move(point_data), path_)),
      declared_points_(point_count),
      values_(specs_.size(), 0),
      file_(path_, "partial", 0),
      entries_(file_entries(specs_, cells_, point_type_, declared_points_)),
      layout_(lay_out(entries_)) {}

void PolyDataStreamWriter::require_open(const char* what) const {
    if (state_ != State::open) {
        throw ValueError(fmt::format("cannot {} '{}': the writer is {}", what, path_.string(),
                                     state_ == State::finished ? "finished" : "broken"));
    }
}

PieceCounts PolyDataStreamWriter::counts(std::uint64_t lines) const {
    return {.points = declared_points_,
            .verts = cells_ == Cells::vertices ? declared_points_ : 0,
            .lines = cells_ == Cells::lines ? lines : 0};
}

// Fixes where everything goes. The header is reserved at its size with the widest possible
// line count, the only number in it not known yet; the field data must be in by now.
void PolyDataStreamWriter::place() {
    if (!streams_.empty()) {
        return;
    }
    header_bytes_ = polydata_header(path_, counts(std::numeric_limits<std::uint64_t>::max()),
                                    field_data_, entries_, layout_)
                        .size();
    streams_.reserve(entries_.size());
    for (std::size_t i = 0; i < entries_.size(); ++i) {
        // Past the array's UInt64 byte count, written by finish().
        streams_.emplace_back(header_bytes_ + layout_.offsets[i] + sizeof(std::uint64_t),
                              kStreamBuffer);
    }
}

void PolyDataStreamWriter::append_bytes(std::size_t entry, const void* data, std::size_t bytes) {
    place();
    try {
        streams_[entry].write(file_, data, bytes);
        unsynced_bytes_ += bytes;
        if (unsynced_bytes_ >= kWritebackBytes) {
            file_.start_writeback();
            unsynced_bytes_ = 0;
        }
    } catch (const Error&) {
        state_ = State::failed;
        throw;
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
    if (point_values_ + count > 3 * declared_points_) {
        throw ValueError(fmt::format("'{}' was declared with {} points, given {} coordinates",
                                     path_.string(), declared_points_, point_values_ + count));
    }
    append_bytes(specs_.size(), data, count * size_of(type));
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
    const std::uint64_t room = entries_[array_index].value_count;
    if (values_[array_index] + count > room) {
        throw ValueError(fmt::format(
            "point-data array '{}' of '{}' was given {} values, more than its {} ({} points x {} "
            "components)",
            spec.name, path_.string(), values_[array_index] + count, room, declared_points_,
            spec.components));
    }
    append_bytes(array_index, data, count * size_of(type));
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
    if (line_points_ + point_count > declared_points_) {
        throw ValueError(fmt::format("line {} of '{}' ends at point {}, past the {} declared",
                                     line_count_, path_.string(), line_points_ + point_count,
                                     declared_points_));
    }
    const auto end = static_cast<std::int64_t>(line_points_ + point_count);
    append_bytes(entries_.size() - 1, &end, sizeof end);
    line_points_ += point_count;
    ++line_count_;
}

void PolyDataStreamWriter::add_field_data(std::string name, std::vector<double> values) {
    require_open("add field data to");
    if (!streams_.empty()) {
        throw ValueError(fmt::format(
            "field data '{}' of '{}' comes after the first points or values; the header is laid "
            "out by then, so add field data first",
            name, path_.string()));
    }
    FieldArray field{std::move(name), std::move(values)};
    // Checked here, not at finish(), so the mistake surfaces where it is made.
    check_field_data(path_, field);
    for (const auto& f : field_data_) {
        if (f.name == field.name) {
            throw ValueError(
                fmt::format("field data '{}' of '{}' is given twice", field.name, path_.string()));
        }
    }
    field_data_.push_back(std::move(field));
}

void PolyDataStreamWriter::set_time(double time) {
    add_field_data("TimeValue", {time});
}

void PolyDataStreamWriter::check_totals() const {
    const std::uint64_t points = declared_points_;
    if (point_values_ != 3 * points) {
        throw ValueError(fmt::format("'{}' was given {} coordinates, expected {} ({} points x 3)",
                                     path_.string(), point_values_, 3 * points, points));
    }
    for (std::size_t i = 0; i < specs_.size(); ++i) {
        const std::uint64_t expected = entries_[i].value_count;
        if (values_[i] != expected) {
            throw ValueError(fmt::format(
                "point-data array '{}' of '{}' has {} values, expected {} ({} points x {} "
                "components)",
                specs_[i].name, path_.string(), values_[i], expected, points,
                specs_[i].components));
        }
    }
    if (cells_ == Cells::lines && line_points_ != points) {
        throw ValueError(fmt::format("the {} lines of '{}' cover {} points, but it has {}",
                                     line_count_, path_.string(), line_points_, points));
    }
}

// The generated cell arrays: connectivity, and for vertices their offsets.
void PolyDataStreamWriter::write_cells() {
    const std::size_t connectivity = specs_.size() + 1;
    const auto put = [this](std::size_t entry) {
        return [this, entry](std::span<const std::int64_t> v) {
            streams_[entry].write(file_, v.data(), v.size_bytes());
        };
    };
    write_int64_sequence(put(connectivity), 0, 1, declared_points_);
    if (cells_ == Cells::vertices) {
        write_int64_sequence(put(connectivity + 1), 1, 1, declared_points_);
    } else {
        entries_.back().value_count = line_count_;
    }
}

// The byte count before each array, the header (now with the line count) and the footer.
void PolyDataStreamWriter::write_frame() {
    for (std::size_t i = 0; i < entries_.size(); ++i) {
        streams_[i].flush(file_);
        const std::uint64_t bytes = byte_count(entries_[i]);
        file_.write_at(header_bytes_ + layout_.offsets[i], &bytes, sizeof bytes);
    }
    const std::string header =
        polydata_header(path_, counts(line_count_), field_data_, entries_, layout_, header_bytes_);
    file_.write_at(0, header.data(), header.size());
    const std::string_view footer = polydata_footer();
    file_.write_at(streams_[layout_.order.back()].end(), footer.data(), footer.size());
}

void PolyDataStreamWriter::finish() {
    require_open("finish");
    // Checked before anything is closed, so a caller may still append what is missing.
    check_totals();
    state_ = State::failed;
    place();
    write_cells();
    write_frame();
    file_.commit();
    state_ = State::finished;
    streams_.clear();
}

}  // namespace granary::vtk_xml
