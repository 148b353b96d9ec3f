#pragma once
// Builds a directory under a temporary name and renames it into place only when complete, so a
// failure or kill never leaves a half-written output folder under the final name.

#include <filesystem>

namespace granary {

/// A staging folder beside `target`; commit() renames it to `target`, else it is removed.
class StagedDirectory {
  public:
    /// Throws ValueError if `target` exists and `replace` is false.
    StagedDirectory(std::filesystem::path target, bool replace);
    ~StagedDirectory();
    StagedDirectory(const StagedDirectory&) = delete;
    StagedDirectory& operator=(const StagedDirectory&) = delete;

    /// The folder to write into.
    [[nodiscard]] const std::filesystem::path& path() const { return staging_; }
    [[nodiscard]] const std::filesystem::path& target() const { return target_; }
    /// Moves the staging folder to the target name (replacing an old one if allowed).
    void commit();

  private:
    std::filesystem::path target_;
    std::filesystem::path staging_;
    bool replace_;
    bool committed_ = false;
};

}  // namespace granary
