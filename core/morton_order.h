#pragma once
// Points in Morton (Z-order) of their positions, so that points near each other in space are near
// each other in the order: the store's rows (bricks of consecutive rows stay compact) and the
// OpenGL backend's buffers (its atomics and list writes then touch memory a few lines at a time).

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace granary {

/// The indices of the points x y z at xyz[stride·i …] (i < xyz.size() / stride) in Morton order:
/// 10 bits an axis over the bounding box of the finite coordinates (a non-finite coordinate
/// counts as the box's low side), sorted by a parallel radix sort in which equal codes keep
/// their input order. Throws ValueError for 2^32 points or more, or a stride under 3.
[[nodiscard]] std::vector<std::uint32_t> morton_order(std::span<const float> xyz,
                                                      std::size_t stride);

}  // namespace granary
