#pragma once
// A streaming writer of one VTK XML PolyData file (.vtp) with a raw appended block, for
// particles (one vertex cell per point) and pathlines (polylines of consecutive points). The
// number of points is declared up front, so every array whose length follows from it has a
// known place in the file: each one is buffered and written straight there (pwrite) as its
// pieces arrive, whatever the interleaving. Only the line offsets, whose number is not known
// until the end, come last; the header, reserved at its largest size, is written at finish().
// Memory stays bounded (one buffer per array) however many points there are, and nothing is
// copied twice.

#include <cstdint>
#include <filesystem>
#include <ranges>
#include <span>
#include <string>
#include <vector>

#include "core/staged_file.h"
#include "formats/vtk_xml/placed_stream.h"
#include "formats/vtk_xml/polydata_document.h"
#include "formats/vtk_xml/value_type.h"

namespace granary::vtk_xml {

/// How the points are joined into cells.
enum class Cells {
    /// One vertex cell per point (particles).
    vertices,
    /// Polylines over consecutive points, sized by append_line() (pathlines).
    lines,
};

/// Writes one .vtp of `point_count` points whose coordinates, point data and line sizes arrive
/// in pieces, in any interleaving. Pieces need not hold whole tuples; more values than the
/// declared points hold are refused at once, fewer at finish().
class PolyDataStreamWriter {
  public:
    /// `point_type` is float32 or float64; throws ValueError on a bad spec, IoError if the
    /// temporary beside `path` cannot be created.
    PolyDataStreamWriter(std::filesystem::path path, Cells cells, ValueType point_type,
                         std::vector<ArraySpec> point_data, std::uint64_t point_count);
    /// Without finish(), removes the temporary and leaves nothing under `path`.
    ~PolyDataStreamWriter() = default;
    PolyDataStreamWriter(PolyDataStreamWriter&&) noexcept = default;
    PolyDataStreamWriter& operator=(PolyDataStreamWriter&&) = delete;
    PolyDataStreamWriter(const PolyDataStreamWriter&) = delete;
    PolyDataStreamWriter& operator=(const PolyDataStreamWriter&) = delete;

    /// Appends coordinates x y z x y z ...; the type must match `point_type`.
    void append_points(std::span<const float> xyz);
    void append_points(std::span<const double> xyz);

    /// Appends values of point-data array `array_index`; the element type must match its spec.
    template <std::ranges::contiguous_range R>
    void append_point_data(std::size_t array_index, const R& values) {
        using T = std::ranges::range_value_t<R>;
        append_raw(array_index, value_type_of<T>(), std::ranges::data(values),
                   std::ranges::size(values));
    }

    /// Appends one polyline over the next `point_count` points (lines only). A polyline needs
    /// at least one point: a one-point line is kept (a pathline seen once), an empty one is a
    /// ValueError, so that cell i is always the i-th call.
    void append_line(std::uint64_t point_count);

    /// Adds a Float64 field-data array, e.g. a step number; a non-finite value is a ValueError.
    /// Field data sit in the header, whose size is fixed by the first append: after it, this
    /// is a ValueError.
    void add_field_data(std::string name, std::vector<double> values);
    /// Records the dataset's time as field data "TimeValue", which ParaView shows as its time.
    void set_time(double time);

    /// Finishes the file and commits it in place. Throws ValueError if the totals disagree
    /// (array lengths against the point count, line sizes against the points), IoError on I/O.
    void finish();

    [[nodiscard]] const std::filesystem::path& path() const { return path_; }
    /// Coordinates appended so far, divided by three.
    [[nodiscard]] std::uint64_t point_count() const { return point_values_ / 3; }
    /// The points declared at construction.
    [[nodiscard]] std::uint64_t declared_points() const { return declared_points_; }

  private:
    void append_raw(std::size_t array_index, ValueType type, const void* data, std::size_t count);
    void append_coordinates(ValueType type, const void* data, std::size_t count);
    void append_bytes(std::size_t entry, const void* data, std::size_t bytes);
    void place();
    void write_cells();
    void write_frame();
    void require_open(const char* what) const;
    void check_totals() const;
    [[nodiscard]] PieceCounts counts(std::uint64_t lines) const;

    std::filesystem::path path_;
    Cells cells_;
    ValueType point_type_;
    std::vector<ArraySpec> specs_;
    std::uint64_t declared_points_;
    std::vector<std::uint64_t> values_;
    std::uint64_t point_values_ = 0;
    std::uint64_t line_count_ = 0;
    std::uint64_t line_points_ = 0;
    std::vector<FieldArray> field_data_;
    StagedFile file_;
    // Every array of the file: the point data, then Points, connectivity and offsets.
    std::vector<ArrayEntry> entries_;
    AppendedLayout layout_;
    std::size_t header_bytes_ = 0;
    std::uint64_t unsynced_bytes_ = 0;  // appended since the disk was last asked to write
    // One per entry once placed (the first append, or finish()).
    std::vector<PlacedStream> streams_;
    enum class State { open, finished, failed } state_ = State::open;
};

}  // namespace granary::vtk_xml
