#pragma once
// `granary info run.granary`: what a store holds.

#include <string>

namespace granary::cli {

/// Prints the summary of the store at `path` (as JSON with `json`); returns the exit code.
int print_store_info(const std::string& path, bool json);

}  // namespace granary::cli
