#pragma once
// Reads EnSight measured (particle) geometry and variable files: per measured node (EnSight 6
// style in both dialects, §6), per node and per element of the model parts (§7).

#include <optional>
#include <span>
#include <vector>

#include "formats/ensight/ensight_data.h"
#include "formats/ensight/step_source.h"

namespace granary::ensight {

/// One step of a measured geometry file.
struct MeasuredGeometry {
    std::string description;
    /// Ids exactly as written, and interleaved x y z, in file order.
    MeasuredParticles particles;
    std::optional<ByteOrder> byte_order;
    std::size_t end_offset = 0;
    std::size_t end_line = 1;
};

/// Reads one step of measured geometry.
MeasuredGeometry read_measured_geometry(const StepSource& source);
/// The same into `into`, whose arrays are reused: a caller that reads step after step keeps
/// their memory instead of allocating and clearing it every time.
void read_measured_geometry(const StepSource& source, MeasuredGeometry& into);

/// Reads `count` particles' values of a per-measured-node variable (`components` interleaved
/// per particle: 1 scalar, 3 vector).
std::vector<float> read_measured_variable(const StepSource& source, std::size_t count,
                                          int components);
/// The same into `into`, reusing its memory.
void read_measured_variable(const StepSource& source, std::size_t count, int components,
                            std::vector<float>& into);

/// Reads a per-node variable for `parts` (as returned by read_geometry): one vector per part,
/// `components` interleaved values per node (1, 3, 6 symmetric tensor 11 22 33 12 13 23, or 9).
/// Values the file leaves undefined (Gold `undef`, `partial`, parts left out) are NaN.
std::vector<std::vector<float>> read_node_variable(const StepSource& source, Dialect dialect,
                                                   std::span<const Part> parts, int components);

/// Reads a per-element variable for `parts`: one vector per part, elements in block order,
/// `components` interleaved values per element. Undefined values are NaN.
std::vector<std::vector<float>> read_element_variable(const StepSource& source, Dialect dialect,
                                                      std::span<const Part> parts, int components);

}  // namespace granary::ensight
