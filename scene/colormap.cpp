#include "scene/colormap.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>

#include "core/error.h"

namespace granary::render {

// The tables, generated into colormap_tables.cpp by tools/scripts/extract_colormaps.py.
namespace tables {
extern const float kViridis[256][3];
extern const float kPlasma[256][3];
extern const float kCoolwarm[256][3];
extern const float kTurbo[256][3];
}  // namespace tables

namespace {

std::vector<glm::vec3> to_vectors(const float (*rows)[3], std::size_t n) {
    std::vector<glm::vec3> out;
    out.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        out.emplace_back(rows[i][0], rows[i][1], rows[i][2]);
    }
    return out;
}

const std::vector<ColorMap>& all_maps() {
    static const std::vector<ColorMap> maps = [] {
        std::vector<ColorMap> m;
        m.emplace_back("viridis", to_vectors(tables::kViridis, 256));
        m.emplace_back("plasma", to_vectors(tables::kPlasma, 256));
        m.emplace_back("coolwarm", to_vectors(tables::kCoolwarm, 256));
        m.emplace_back("turbo", to_vectors(tables::kTurbo, 256));
        m.emplace_back("greyscale", std::vector<glm::vec3>{glm::vec3(0.0f), glm::vec3(1.0f)});
        return m;
    }();
    return maps;
}

// NaN fails both comparisons and so becomes 0.
float clamp_unit(float c) {
    if (!(c > 0.0f)) {
        return 0.0f;
    }
    return c < 1.0f ? c : 1.0f;
}

}  // namespace

ColorMap::ColorMap(std::string name, std::vector<glm::vec3> table)
    : name_(std::move(name)), table_(std::move(table)) {
    if (table_.size() < 2) {
        throw ValueError(
            fmt::format("colour map '{}' needs at least 2 entries, has {}", name_, table_.size()));
    }
}

const ColorMap& ColorMap::named(std::string_view name) {
    for (const auto& m : all_maps()) {
        if (m.name() == name) {
            return m;
        }
    }
    throw ValueError(fmt::format("unknown colour map '{}'; the colour maps are: {}", name,
                                 fmt::join(names(), ", ")));
}

std::vector<std::string> ColorMap::names() {
    std::vector<std::string> out;
    for (const auto& m : all_maps()) {
        out.push_back(m.name());
    }
    return out;
}

glm::vec3 ColorMap::sample_srgb(float t) const {
    const auto n = table_.size();
    const float x = clamp_unit(t) * static_cast<float>(n - 1);
    const auto i = std::min(static_cast<std::size_t>(std::floor(x)), n - 2);
    const float f = x - static_cast<float>(i);
    // a(1 - f) + b f gives the entries themselves exactly at f = 0 and f = 1.
    return table_[i] * (1.0f - f) + table_[i + 1] * f;
}

glm::vec3 ColorMap::sample_linear(float t) const {
    const auto c = sample_srgb(t);
    return {srgb_to_linear(c.x), srgb_to_linear(c.y), srgb_to_linear(c.z)};
}

// Evaluated in double so that the float result is the correctly rounded one.
float srgb_to_linear(float c) {
    const double v = clamp_unit(c);
    return static_cast<float>(v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
}

float linear_to_srgb(float c) {
    const double v = clamp_unit(c);
    return static_cast<float>(v <= 0.0031308 ? v * 12.92 : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055);
}

}  // namespace granary::render
