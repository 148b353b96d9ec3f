#pragma once
// A whole file mapped read-only into memory: the readers index into it instead of copying, and
// every size check can compare against the bytes that really follow.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace granary::ensight {

/// The bytes of one file, mapped read-only (empty files need no mapping).
class FileBytes {
  public:
    /// Maps `path`; throws IoError naming the file if it cannot be opened or mapped.
    static std::shared_ptr<const FileBytes> open(const std::filesystem::path& path);
    /// A copy of `bytes` that reads as if it were the file `name` (for tests and fuzzing).
    static std::shared_ptr<const FileBytes> from_memory(std::string_view bytes,
                                                        const std::filesystem::path& name);
    ~FileBytes();
    FileBytes(const FileBytes&) = delete;
    FileBytes& operator=(const FileBytes&) = delete;

    [[nodiscard]] const char* data() const { return data_; }
    [[nodiscard]] std::size_t size() const { return size_; }
    [[nodiscard]] std::string_view view() const { return {data_, size_}; }
    [[nodiscard]] const std::filesystem::path& path() const { return path_; }
    /// Copies `bytes` bytes from `offset` into `dest`. Large arrays go through the file
    /// descriptor (pread) rather than the mapping, which saves a page fault per 4 KiB.
    void copy(std::size_t offset, void* dest, std::size_t bytes) const;

  private:
    FileBytes(std::filesystem::path path, const char* data, std::size_t size, bool mapped, int fd);

    std::filesystem::path path_;
    const char* data_;
    std::size_t size_;
    bool mapped_;
    int fd_;
    std::string owned_;
};

}  // namespace granary::ensight
