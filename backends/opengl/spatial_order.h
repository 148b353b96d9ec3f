#pragma once
// The order particles go to the GPU in: along a Morton (Z-order) curve through their bounding
// box, so that particles near each other in space are near each other in the buffers. The
// compute rasteriser's atomics, list writes and reads then touch memory a few lines at a time
// instead of at random, whatever order the run wrote them in.

#include <glm/vec4.hpp>

#include <cstdint>
#include <vector>

namespace granary::render::gl {

/// The particles' indices in Morton order of their centres (10 bits an axis over the bounding
/// box, sorted by a parallel radix sort; equal codes keep their input order). At most 2^32
/// particles.
std::vector<std::uint32_t> morton_order(const std::vector<glm::vec4>& spheres);

}  // namespace granary::render::gl
