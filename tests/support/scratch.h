#pragma once
// Scratch files for tests: one folder per process and test, because ctest runs every test case
// as its own process, in parallel.

#include <filesystem>
#include <string>
#include <vector>

namespace granary::testing {

/// `name` inside a folder that belongs to the running test alone (created if needed).
std::filesystem::path scratch_path(const std::string& name);

/// The names in `dir`, sorted: what a writer left behind.
std::vector<std::string> folder_entries(const std::filesystem::path& dir);

}  // namespace granary::testing
