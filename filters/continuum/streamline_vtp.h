#pragma once
// Streamlines as a VTK PolyData file (.vtp) laid out as vtkStreamTracer's output, so that a
// ParaView pipeline built on its Stream Tracer works on ours: one polyline per line; point data
// the vector field under the grid's name, `speed`, `IntegrationTime` (Float64, negative
// backward) and any sampled grids; cell data `ReasonForTermination` and `SeedIds` (Int32).

#include <filesystem>
#include <string>
#include <vector>

#include "filters/continuum/streamlines.h"

namespace granary::filters {

/// A grid sampled at every point of the lines, in order (sample_along).
struct SampledField {
    std::string name;
    std::vector<float> values;
};

/// Writes `lines` to `path` atomically, the field's vectors named `vector_name`. Throws
/// ValueError when a sampled field's length or name does not fit (a name may not repeat one
/// of the arrays above), IoError on I/O.
void write_streamlines_vtp(const std::filesystem::path& path, const std::vector<Streamline>& lines,
                           const std::string& vector_name, const std::vector<SampledField>& fields);

/// The point-data names the file always has besides the sampled fields.
[[nodiscard]] std::vector<std::string> streamline_array_names(const std::string& vector_name);

}  // namespace granary::filters
