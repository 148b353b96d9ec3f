#pragma once
// "Did you mean": the closest of a list of names to a word a user typed.

#include <cstddef>
#include <span>
#include <string_view>

namespace granary {

/// Levenshtein distance (insertions, deletions, substitutions) between `a` and `b`.
[[nodiscard]] std::size_t edit_distance(std::string_view a, std::string_view b);

/// The name of `names` closest to `word`, or empty when none is within `max_edits` (2 by
/// default: further away is not a typo).
[[nodiscard]] std::string_view closest_name(std::string_view word,
                                            std::span<const std::string_view> names,
                                            std::size_t max_edits = 2);

}  // namespace granary
