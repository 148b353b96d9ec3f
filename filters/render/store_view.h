#pragma once
// What a store's steps look like when nobody says otherwise: the policy that turns a view's
// options (as typed on a command line) into scenes and a camera. Shared by `granary render` and
// any later interactive viewer, so that both show a store the same way.

#include <cstddef>
#include <optional>
#include <string>
#include <utility>

#include "filters/render/store_scene.h"
#include "formats/vtk_xml/vtp_polyline_reader.h"
#include "scene/scene.h"

namespace granary::filters {

/// What a view of a store's steps should show; empty or unset members take the defaults.
struct ViewOptions {
    /// Attribute colouring the particles; empty: "velocity" when the store has it. "type"
    /// finds the store's particle type whatever the exporter called it (material, species…).
    std::string color_by;
    std::string colormap = "viridis";
    /// Unset: the attribute's range over every step of the view (one range for a sequence).
    std::optional<std::pair<float, float>> color_range;
    std::string opacity_by;
    std::optional<std::pair<float, float>> opacity_range;
    float opacity_lo = 0.1f;
    float opacity_hi = 1.0f;
    bool surfaces = true;
    float surface_opacity = 1.0f;
    /// Particle radius for stores without a radius or diameter attribute (0: none given).
    float radius = 0.0f;
    /// Polylines (.vtp) drawn as tubes in every frame; empty: none.
    std::string pathlines;
    /// Point array of the pathlines that colours them; empty: one colour.
    std::string pathlines_color_by;
    /// 0: half the median particle radius (or 0.2 % of the scene's diagonal without particles).
    float tube_radius = 0.0f;
};

/// The default view of `bounds`: from the front, to the left and above, z up, fitted.
render::Camera default_camera(const render::Bounds& bounds, int width, int height);

/// The camera of `camera_file` (fitted when the file asks for it), or the default camera when
/// the name is empty; returned with auto_fit off, so that saving it reproduces the view.
render::Camera choose_camera(const std::string& camera_file, const render::Bounds& bounds,
                             int width, int height);

/// Half the median radius of the scene's first particle batch; 0 without particles.
float half_median_particle_radius(const render::Scene& scene);

/// `lines` as tubes named `name` of `radius`, coloured by their values (plasma over their
/// range) or, without values, one orange: pathlines and streamlines alike.
render::TubeSet polyline_tubes(const vtk_xml::Polylines& lines, std::string name, float radius);

/// `lines` as pathline tubes of `radius` (0: the default above).
render::TubeSet pathline_tubes(const vtk_xml::Polylines& lines, const render::Scene& scene,
                               float radius);

/// Steps `first`…`last` of a store as the options ask, the defaults resolved once for all.
class StoreView {
  public:
    StoreView(const store::Store& store, const ViewOptions& options, std::size_t first,
              std::size_t last);

    /// The particles, surfaces and pathlines of `step`.
    [[nodiscard]] render::Scene scene(std::size_t step) const;
    /// The request with the defaults resolved (colour-by, colour range, colour map).
    [[nodiscard]] const StoreSceneRequest& request() const { return request_; }
    [[nodiscard]] std::size_t pathline_count() const { return lines_ ? lines_->line_count() : 0; }

  private:
    const store::Store& store_;
    StoreSceneRequest request_;
    std::optional<vtk_xml::Polylines> lines_;
    float tube_radius_ = 0.0f;
};

}  // namespace granary::filters
