#pragma once
// Scratch files for tests: one folder per process and test, because ctest runs every test case
// as its own process, in parallel.

#include <filesystem>
#include <string>

namespace granary::testing {

/// `name` inside a folder that belongs to the running test alone (created if needed).
std::filesystem::path scratch_path(const std::string& name);

}  // namespace granary::testing
