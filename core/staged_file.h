#pragma once
// A binary output file under a hidden temporary name beside its final name. Writers stream into
// it (buffered, or at chosen offsets) and commit it only when complete: flush, fsync, rename,
// fsync of the folder, so a crash or error never leaves a partial file under the final name and
// a committed file survives a power cut.

#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

namespace granary {

/// A file `.<target name>.<tag>-<pid>-<n>` beside `target`, removed unless committed
/// (stale_staging.h removes those a killed process left).
class StagedFile {
  public:
    /// Creates the file; throws IoError naming it and the OS error. `buffer_bytes` 0 writes
    /// every piece straight to the file (for writers that write large blocks themselves).
    StagedFile(std::filesystem::path target, std::string_view tag, std::size_t buffer_bytes);
    ~StagedFile();
    StagedFile(StagedFile&& other) noexcept;
    StagedFile& operator=(StagedFile&&) = delete;
    StagedFile(const StagedFile&) = delete;
    StagedFile& operator=(const StagedFile&) = delete;

    /// Appends `bytes` after what was written so far.
    void write(const void* data, std::size_t bytes);
    void write(std::string_view text) { write(text.data(), text.size()); }
    /// Writes `bytes` at `offset` (pwrite), e.g. a header filled in last; the end of the
    /// sequential writes does not move. Bytes never written read as zeros.
    void write_at(std::uint64_t offset, const void* data, std::size_t bytes);
    /// Flushes the buffer and starts writing what the file holds to disk without waiting, so
    /// that commit() waits less: a writer of a large file calls it every few MB, and the disk
    /// works while it goes on.
    void start_writeback();
    /// Flushes and closes, without fsync (a file that is read back, never committed); throws
    /// IoError if the data did not reach the file.
    void close();
    /// Opens the file again after close(), so that commit() can flush and rename it once a
    /// library that writes files by name (OpenVDB) has written it.
    void reopen();
    /// Flushes, fsyncs, closes, renames the file to the target name (replacing what is there)
    /// and fsyncs the folder: when this returns the target is on disk. Inside a folder that a
    /// StagedDirectory is filling, only renames: that folder's commit flushes it.
    void commit();
    /// Closes and removes the file now, ignoring errors (its data is no longer wanted).
    void discard();

    [[nodiscard]] const std::filesystem::path& path() const { return path_; }
    [[nodiscard]] const std::filesystem::path& target() const { return target_; }
    /// The bytes appended by write() (not those placed by write_at()).
    [[nodiscard]] std::uint64_t bytes_written() const { return bytes_; }

  private:
    void flush_buffer();
    void require_open() const;

    std::filesystem::path target_;
    std::filesystem::path path_;
    int fd_ = -1;
    std::vector<char> buffer_;
    std::size_t buffered_ = 0;
    std::uint64_t bytes_ = 0;
    bool owns_path_ = true;
};

}  // namespace granary
