#pragma once
// `granary render` as a function, so that `granary demo` renders through the same code.

#include <string>
#include <vector>

namespace granary::cli {

/// The options of `granary render` (see its --help).
struct RenderRequest {
    std::string store;
    std::size_t step = 0;
    std::string steps;
    std::string backend = "embree";
    std::string mode;
    std::string quality = "interactive";
    int samples = 16;
    std::string camera;
    std::string save_camera;
    std::string color_by;
    std::string colormap = "viridis";
    std::string range;
    std::string opacity_by;
    std::string opacity_range;
    std::string opacity = "0.1:1";
    std::string surfaces = "on";
    float surface_opacity = 1.0f;
    std::string pathlines;
    std::string pathlines_color_by;
    float tube_radius = 0.0f;
    std::string grid;
    std::vector<std::string> slices;
    std::string slice_colormap = "coolwarm";
    std::string slice_range;
    std::vector<std::string> contours;
    std::vector<std::string> isosurfaces;
    std::string streamlines;
    std::string streamlines_color_by;
    float radius = 0.0f;
    int width = 1920;
    int height = 1080;
    bool colorbar = false;
    std::string output;
    bool json = false;
    bool quiet = false;
};

/// Renders the frames `r` asks for and prints the summary; returns the exit code.
int run_render(const RenderRequest& r);

}  // namespace granary::cli
