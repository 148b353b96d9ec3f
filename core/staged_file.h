#pragma once
// A binary output file under a hidden temporary name beside its final name. Writers stream into
// it and rename it into place only when complete, so a crash or error never leaves a partial
// file under the final name; array spools use the same class and are simply never committed.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string_view>

namespace granary {

/// A buffered file `.<target name>.<tag>-<pid>-<n>` beside `target`, removed unless committed.
class StagedFile {
  public:
    /// Creates the file; throws IoError naming it and the OS error.
    StagedFile(std::filesystem::path target, std::string_view tag, std::size_t buffer_bytes);
    ~StagedFile();
    StagedFile(StagedFile&& other) noexcept;
    StagedFile& operator=(StagedFile&&) = delete;
    StagedFile(const StagedFile&) = delete;
    StagedFile& operator=(const StagedFile&) = delete;

    void write(const void* data, std::size_t bytes);
    void write(std::string_view text) { write(text.data(), text.size()); }
    /// Flushes and closes; throws IoError if the data did not reach the file.
    void close();
    /// Closes, then renames the file to the target name (replacing what is there).
    void commit();
    /// Closes and removes the file now, ignoring errors (its data is no longer wanted).
    void discard();
    /// Appends this file's bytes (after close()) to `out`; throws IoError if fewer come back.
    void copy_to(StagedFile& out) const;

    [[nodiscard]] const std::filesystem::path& path() const { return path_; }
    [[nodiscard]] const std::filesystem::path& target() const { return target_; }
    [[nodiscard]] std::uint64_t bytes_written() const { return bytes_; }

  private:
    std::filesystem::path target_;
    std::filesystem::path path_;
    std::FILE* file_ = nullptr;
    std::uint64_t bytes_ = 0;
    bool owns_path_ = true;
};

}  // namespace granary
