#pragma once
// Where streamlines start: points on a line, on a square in a plane, or read from a text file,
// written on the command line as `line:…`, `plane:…` or `points:FILE` (docs/streamlines.md).

#include <array>
#include <cstddef>
#include <filesystem>
#include <string_view>
#include <vector>

namespace granary::filters {

using Point3 = std::array<double, 3>;

/// `count` points evenly spaced from `a` to `b`, both included; one point is the midpoint.
/// Throws ValueError when `count` is 0.
[[nodiscard]] std::vector<Point3> line_seeds(const Point3& a, const Point3& b, std::size_t count);

/// `count` × `count` points evenly spaced over a square of side `size` centred on `origin` and
/// perpendicular to `normal` (edges included; one point is the centre). The square's first
/// edge runs along normal × e, where e is the axis least parallel to the normal, so that the
/// same arguments always give the same points. Throws ValueError on a zero normal, a negative
/// size or a count of 0.
[[nodiscard]] std::vector<Point3> plane_seeds(const Point3& origin, const Point3& normal,
                                              double size, std::size_t count);

/// The points of a text file, one a line: three numbers separated by commas, spaces, tabs or
/// semicolons (CSV or .xyz). Blank lines and lines starting with '#' are skipped, and so is a
/// header line (the first other line) that holds no number. Throws IoError when the file cannot
/// be read, FormatError naming the file and line of anything else.
[[nodiscard]] std::vector<Point3> read_seed_points(const std::filesystem::path& path);

/// The seeds a command-line spec names: `line:X0,Y0,Z0:X1,Y1,Z1:N`,
/// `plane:OX,OY,OZ:NX,NY,NZ:SIZE:N` or `points:FILE`. Throws ValueError quoting the spec and
/// the form expected.
[[nodiscard]] std::vector<Point3> parse_seeds(std::string_view spec);

}  // namespace granary::filters
