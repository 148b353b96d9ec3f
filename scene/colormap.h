#pragma once
// Colour maps from their published tables (sRGB entries), sampled the one way both backends
// use (scene/README.md, "Colour maps").

#include <glm/vec3.hpp>

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace granary::render {

class ColorMap {
  public:
    /// The map called `name` (viridis, plasma, coolwarm, turbo, greyscale); throws ValueError
    /// listing the valid names otherwise.
    static const ColorMap& named(std::string_view name);
    /// Every map's name, in help order.
    static std::vector<std::string> names();

    [[nodiscard]] const std::string& name() const { return name_; }
    /// The published table: sRGB colours in [0, 1], first entry for t = 0, last for t = 1.
    [[nodiscard]] std::span<const glm::vec3> table() const { return table_; }
    /// sRGB colour at t in [0, 1] (clamped): linear interpolation between adjacent entries.
    [[nodiscard]] glm::vec3 sample_srgb(float t) const;
    /// Linear-light colour at t: sample_srgb then the sRGB decoding function, per channel.
    [[nodiscard]] glm::vec3 sample_linear(float t) const;

    ColorMap(std::string name, std::vector<glm::vec3> table);

  private:
    std::string name_;
    std::vector<glm::vec3> table_;
};

/// The sRGB transfer functions (IEC 61966-2-1), per channel.
float srgb_to_linear(float c);
float linear_to_srgb(float c);

}  // namespace granary::render
