#pragma once
// Builds an output folder under a hidden temporary name and moves it into place only when
// complete and on disk, so a failure or kill never leaves a half-written output folder under
// the final name, and a committed folder survives a power cut.

#include <filesystem>

namespace granary {

/// A staging folder `.<target name>.partial-<pid>` beside `target`; commit() puts it in place,
/// else it is removed. Staging folders and files of `target` left by processes that are gone
/// are removed when one is made (stale_staging.h).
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
    /// Flushes every file and folder written to disk (one syncfs), then renames the staging
    /// folder to the target name (moving an old one aside first if allowed) and fsyncs the
    /// folder holding it. StagedFiles committed inside it meanwhile were only renamed.
    void commit();

  private:
    std::filesystem::path target_;
    std::filesystem::path staging_;
    bool replace_;
    bool committed_ = false;
};

}  // namespace granary
