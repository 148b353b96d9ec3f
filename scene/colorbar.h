#pragma once
// A colour bar legend drawn into a framebuffer's colour: the map from lo (bottom) to hi (top),
// a thin black frame, five tick values and a label, in a built-in 5 × 7 pixel font.

#include <string>

#include "scene/colormap.h"
#include "scene/framebuffer.h"

namespace granary::render {

/// Where draw_colorbar draws in a width × height image (pixel rectangles, x right, y down).
struct ColorbarLayout {
    /// Size of one font pixel in image pixels (grows with the image).
    int scale = 1;
    /// The colour ramp itself: its top row shows hi, its bottom row lo.
    int bar_x = 0, bar_y = 0, bar_width = 0, bar_height = 0;
    /// Everything drawn, backing panel included; pixels outside are never touched. Already
    /// clipped to the image; empty (width 0) when the image is too small for a bar.
    int box_x = 0, box_y = 0, box_width = 0, box_height = 0;
};

/// The layout for a bar from lo to hi with `label` in a width × height image: 60 % of the
/// height, 3 % of the width, centred vertically at the right edge with its values to its right.
ColorbarLayout colorbar_layout(int width, int height, float lo, float hi, const std::string& label);

/// Draws the bar into fb.rgba (linear colour; drawn pixels get alpha 1, the translucent
/// panel behind composites over the alpha). Row y of the bar shows map.sample_linear(t),
/// t = (bottom row - y) / (bar_height - 1). Letters are drawn upper case; characters the font
/// lacks as '?'. Leaves depth, object and id alone. Throws ValueError if lo or hi is not finite.
void draw_colorbar(Framebuffer& fb, const ColorMap& map, float lo, float hi,
                   const std::string& label);

}  // namespace granary::render
