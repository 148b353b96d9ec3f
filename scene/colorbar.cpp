#include "scene/colorbar.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/error.h"

namespace granary::render {
namespace {

// The font: 7 rows of 5 pixels per glyph, bit 4 the leftmost column.
struct Glyph {
    char c;
    std::array<std::uint8_t, 7> rows;
};

constexpr Glyph kFont[] = {
    {' ', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}},
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},
    {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},
    {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},
    {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},
    {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},
    {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}},
    {',', {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}},
    {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
    {'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}},
    {'_', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}},
    {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}},
    {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
    {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
    {'/', {0x01, 0x01, 0x02, 0x04, 0x08, 0x10, 0x10}},
    {':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}},
    {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
    {'?', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04}},
    {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
    {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}},
    {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
    {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}},
    {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}},
    {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
    {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}},
    {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
    {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}},
    {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
    {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}},
    {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
    {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}},
    {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}},
    {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
    {'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}},
    {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
};

constexpr int kGlyphWidth = 5;
constexpr int kGlyphHeight = 7;
constexpr int kTicks = 5;
constexpr float kPanelOpacity = 0.75f;

const Glyph& glyph(char c) {
    const char upper = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    for (const auto& g : kFont) {
        if (g.c == upper) {
            return g;
        }
    }
    for (const auto& g : kFont) {
        if (g.c == '?') {
            return g;
        }
    }
    return kFont[0];
}

// Width in image pixels of `text` at `scale`: 5 columns per glyph, 1 between glyphs.
int text_width(const std::string& text, int scale) {
    if (text.empty()) {
        return 0;
    }
    return (static_cast<int>(text.size()) * (kGlyphWidth + 1) - 1) * scale;
}

std::vector<std::string> tick_labels(float lo, float hi) {
    std::vector<std::string> out;
    for (int k = 0; k < kTicks; ++k) {
        const double v = static_cast<double>(lo) +
                         (static_cast<double>(hi) - lo) * k / static_cast<double>(kTicks - 1);
        out.push_back(fmt::format("{:.3g}", v));
    }
    return out;
}

// Row of tick k (0 = lo at the bottom, kTicks - 1 = hi at the top).
int tick_row(const ColorbarLayout& l, int k) {
    const int bottom = l.bar_y + l.bar_height - 1;
    return bottom - static_cast<int>(
                        std::lround(static_cast<double>(k) * (l.bar_height - 1) / (kTicks - 1)));
}

// Drawing clipped to the layout's box, which is inside the image.
class Painter {
  public:
    Painter(Framebuffer& fb, const ColorbarLayout& l) : fb_(fb), l_(l) {}

    void set(int x, int y, const glm::vec3& c) {
        if (!inside(x, y)) {
            return;
        }
        float* p = &fb_.rgba[4 * fb_.index(x, y)];
        p[0] = c.x;
        p[1] = c.y;
        p[2] = c.z;
        p[3] = 1.0f;
    }
    void fill(int x0, int y0, int w, int h, const glm::vec3& c) {
        for (int y = y0; y < y0 + h; ++y) {
            for (int x = x0; x < x0 + w; ++x) {
                set(x, y, c);
            }
        }
    }
    // The translucent white panel everything else sits on, so text reads on any background.
    void panel() {
        for (int y = l_.box_y; y < l_.box_y + l_.box_height; ++y) {
            for (int x = l_.box_x; x < l_.box_x + l_.box_width; ++x) {
                float* p = &fb_.rgba[4 * fb_.index(x, y)];
                for (int c = 0; c < 3; ++c) {
                    p[c] = p[c] * (1.0f - kPanelOpacity) + kPanelOpacity;
                }
                p[3] = p[3] * (1.0f - kPanelOpacity) + kPanelOpacity;
            }
        }
    }
    void text(int x0, int y0, const std::string& s) {
        const int scale = l_.scale;
        for (std::size_t i = 0; i < s.size(); ++i) {
            const auto& g = glyph(s[i]);
            const int gx = x0 + static_cast<int>(i) * (kGlyphWidth + 1) * scale;
            for (int row = 0; row < kGlyphHeight; ++row) {
                for (int col = 0; col < kGlyphWidth; ++col) {
                    if ((g.rows[static_cast<std::size_t>(row)] >> (kGlyphWidth - 1 - col)) & 1) {
                        fill(gx + col * scale, y0 + row * scale, scale, scale, glm::vec3(0.0f));
                    }
                }
            }
        }
    }

  private:
    [[nodiscard]] bool inside(int x, int y) const {
        return x >= l_.box_x && x < l_.box_x + l_.box_width && y >= l_.box_y &&
               y < l_.box_y + l_.box_height;
    }
    Framebuffer& fb_;
    const ColorbarLayout& l_;
};

// Geometry shared by the layout and the drawing.
struct Metrics {
    int frame, tick, gap, text_gap, pad, margin, labels_width;
};

Metrics metrics(int width, int scale, const std::vector<std::string>& labels) {
    Metrics m{};
    m.frame = scale;
    m.tick = 2 * scale;
    m.gap = scale;
    m.text_gap = 3 * scale;  // wide enough that a tick never reads as a minus sign
    m.pad = 2 * scale;
    m.margin = std::max(2 * scale, width / 100);
    for (const auto& s : labels) {
        m.labels_width = std::max(m.labels_width, text_width(s, scale));
    }
    return m;
}

// Top left of the label: above the top value (centred on the bar's top row), ending at the
// right margin unless that would start it right of the frame.
std::pair<int, int> title_origin(int width, const ColorbarLayout& l, const Metrics& m,
                                 const std::string& label) {
    const int glyph_h = kGlyphHeight * l.scale;
    const int x = std::min(l.bar_x - m.frame, width - m.margin - text_width(label, l.scale));
    const int y = l.bar_y - glyph_h / 2 - 2 * m.gap - glyph_h;
    return {x, y};
}

}  // namespace

ColorbarLayout colorbar_layout(int width, int height, float lo, float hi,
                               const std::string& label) {
    ColorbarLayout l;
    if (width <= 0 || height <= 0) {
        return l;
    }
    l.scale = std::max(1, std::min(width, height) / 300);
    const auto m = metrics(width, l.scale, tick_labels(lo, hi));
    l.bar_height = static_cast<int>(std::lround(0.6 * height));
    l.bar_width = std::max(2 * l.scale, static_cast<int>(std::lround(0.03 * width)));
    l.bar_x = width - m.margin - m.labels_width - m.text_gap - m.tick - m.frame - l.bar_width;
    l.bar_y = (height - l.bar_height) / 2;
    if (l.bar_height < 2 || l.bar_x - m.frame < 0) {
        return ColorbarLayout{l.scale};  // too small to show anything useful
    }

    const int glyph_h = kGlyphHeight * l.scale;
    const auto [title_x, title_y] = title_origin(width, l, m, label);
    const int x0 =
        (label.empty() ? l.bar_x - m.frame : std::min(l.bar_x - m.frame, title_x)) - m.pad;
    const int y0 = (label.empty() ? l.bar_y - glyph_h / 2 : title_y) - m.pad;
    const int x1 = width - m.margin + m.pad;
    const int y1 = l.bar_y + l.bar_height + m.frame + std::max(m.pad, glyph_h / 2 + m.pad);
    l.box_x = std::max(0, x0);
    l.box_y = std::max(0, y0);
    l.box_width = std::min(width, x1) - l.box_x;
    l.box_height = std::min(height, y1) - l.box_y;
    return l;
}

void draw_colorbar(Framebuffer& fb, const ColorMap& map, float lo, float hi,
                   const std::string& label) {
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
        throw ValueError(fmt::format("colour bar range must be finite, not {} .. {}", lo, hi));
    }
    const auto l = colorbar_layout(fb.width, fb.height, lo, hi, label);
    if (l.box_width <= 0 || l.box_height <= 0) {
        return;
    }
    const auto labels = tick_labels(lo, hi);
    const auto m = metrics(fb.width, l.scale, labels);
    const glm::vec3 black(0.0f);
    Painter paint(fb, l);
    paint.panel();

    const int bottom = l.bar_y + l.bar_height - 1;
    for (int y = l.bar_y; y <= bottom; ++y) {
        const float t = static_cast<float>(bottom - y) / static_cast<float>(l.bar_height - 1);
        paint.fill(l.bar_x, y, l.bar_width, 1, map.sample_linear(t));
    }
    // Frame just outside the ramp, so every ramp pixel shows the map.
    const int fx = l.bar_x - m.frame;
    const int fy = l.bar_y - m.frame;
    const int fw = l.bar_width + 2 * m.frame;
    const int fh = l.bar_height + 2 * m.frame;
    paint.fill(fx, fy, fw, m.frame, black);
    paint.fill(fx, fy + fh - m.frame, fw, m.frame, black);
    paint.fill(fx, fy, m.frame, fh, black);
    paint.fill(fx + fw - m.frame, fy, m.frame, fh, black);

    const int glyph_h = kGlyphHeight * l.scale;
    const int tick_x = l.bar_x + l.bar_width + m.frame;
    for (int k = 0; k < kTicks; ++k) {
        const int row = tick_row(l, k);
        paint.fill(tick_x, row - m.frame / 2, m.tick, m.frame, black);
        paint.text(tick_x + m.tick + m.text_gap, row - glyph_h / 2,
                   labels[static_cast<std::size_t>(k)]);
    }
    if (!label.empty()) {
        const auto [title_x, title_y] = title_origin(fb.width, l, m, label);
        paint.text(title_x, title_y, label);
    }
}

}  // namespace granary::render
