#pragma once
// Continuum overlays over a store's particles: what a grid file (coarse-grained or fluid
// fields) and a streamline file add to a scene — slices coloured by a field through per-vertex
// scalars, contour lines of a field on every slice and streamlines as tubes, iso-surfaces as
// meshes — with their colour ranges and tube radii chosen once. Shared by `granary render` and
// any later viewer; the geometry comes from filters/continuum.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "scene/scene.h"

namespace granary::filters {

/// A slice of FIELD through ORIGIN with normal NORMAL (`--slice FIELD:X,Y,Z:NX,NY,NZ`).
struct SliceRequest {
    std::string field;
    std::array<double, 3> origin{};
    std::array<double, 3> normal{};
};

/// Iso-lines of FIELD at the levels, drawn on every slice (`--contours FIELD:V1,V2,…`).
struct ContourRequest {
    std::string field;
    std::vector<float> levels;
};

/// The surface where FIELD equals VALUE (`--isosurface FIELD:V`).
struct IsosurfaceRequest {
    std::string field;
    float value = 0.0f;
};

/// What to overlay; empty members add nothing.
struct OverlayOptions {
    /// The .vdb file the slices, contours and iso-surfaces read their fields from.
    std::string grid_file;
    std::vector<SliceRequest> slices;
    std::vector<ContourRequest> contours;
    std::vector<IsosurfaceRequest> isosurfaces;
    /// Polylines (.vtp) drawn as tubes, coloured by `streamlines_color_by`.
    std::string streamlines;
    /// Point array colouring the streamlines; empty: "speed" when the file has it, else its
    /// first point array, else one colour.
    std::string streamlines_color_by;
    /// Colour map of the slices.
    std::string slice_colormap = "coolwarm";
    /// Colour range of every slice; unset: each slice over the range of its own values.
    std::optional<std::pair<float, float>> slice_range;
    /// Radius of contour and stream tubes; 0: a quarter of the grid's voxel (0.2 % of the
    /// scene's diagonal for streamlines without a grid).
    float tube_radius = 0.0f;
};

/// Parsers of the option words above; a ValueError names `what` (the option) and the word.
SliceRequest parse_slice(std::string_view text, std::string_view what = "--slice");
ContourRequest parse_contours(std::string_view text, std::string_view what = "--contours");
IsosurfaceRequest parse_isosurface(std::string_view text, std::string_view what = "--isosurface");

/// The overlay geometry, computed once from the files (a grid file is one instant: the same
/// overlay goes over every frame of a sequence).
class ContinuumOverlay {
  public:
    /// Reads the grids and lines and computes every slice, contour, surface and tube. Throws
    /// ValueError naming the option for a missing field or nothing to draw, IoError for files.
    explicit ContinuumOverlay(const OverlayOptions& options);

    /// Appends the overlay's meshes and tube sets to `scene` (after what it has). Tubes whose
    /// radius was left to the default and have no grid take 0.2 % of the scene's diagonal.
    void add_to(render::Scene& scene) const;

    [[nodiscard]] bool empty() const { return meshes_.empty() && tubes_.empty(); }
    [[nodiscard]] std::size_t slice_count() const { return slice_count_; }
    [[nodiscard]] std::size_t contour_line_count() const { return contour_lines_; }
    [[nodiscard]] std::size_t isosurface_triangle_count() const { return surface_triangles_; }
    [[nodiscard]] std::size_t streamline_count() const { return streamlines_; }

  private:
    std::vector<render::TriangleMesh> meshes_;
    std::vector<render::TubeSet> tubes_;
    bool streamline_radius_from_scene_ = false;
    std::size_t slice_count_ = 0;
    std::size_t contour_lines_ = 0;
    std::size_t surface_triangles_ = 0;
    std::size_t streamlines_ = 0;
};

}  // namespace granary::filters
