#pragma once
// An exclusive advisory lock (flock) on a lock file, so that processes that write the same
// output take turns. The kernel drops the lock when its holder exits, however it exits, so a
// killed writer never leaves a lock behind.

#include <cstdint>
#include <filesystem>
#include <optional>

namespace granary {

/// Holds the lock on one lock file until destroyed; the file holds the holder's process id.
class FileLock {
  public:
    /// Takes the lock on `path`, creating the file if needed: at once, or nothing if another
    /// process holds it (`wait` false), or after waiting for it to be released (`wait` true).
    /// Throws IoError if the file cannot be created or locked.
    [[nodiscard]] static std::optional<FileLock> acquire(const std::filesystem::path& path,
                                                         bool wait);
    /// The process id the lock file names (its current or last holder), 0 if none.
    [[nodiscard]] static std::int64_t holder(const std::filesystem::path& path);

    FileLock(FileLock&& other) noexcept;
    FileLock& operator=(FileLock&& other) noexcept;
    FileLock(const FileLock&) = delete;
    FileLock& operator=(const FileLock&) = delete;
    ~FileLock();

    [[nodiscard]] const std::filesystem::path& path() const { return path_; }

  private:
    FileLock(std::filesystem::path path, int fd) : path_(std::move(path)), fd_(fd) {}

    std::filesystem::path path_;
    int fd_ = -1;
};

}  // namespace granary
