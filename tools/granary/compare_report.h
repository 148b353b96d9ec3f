#pragma once
// The comparison table of two framebuffers, as `granary compare` prints it.

#include <string>

#include "scene/framebuffer_compare.h"

namespace granary::cli {

/// Prints `r` (candidate held to reference) with each threshold of `t` and its verdict; names
/// the diff picture when `diff` is not empty.
void print_compare_table(const std::string& reference, const std::string& candidate,
                         const std::string& diff, const render::CompareThresholds& t,
                         const render::CompareResult& r);

}  // namespace granary::cli
