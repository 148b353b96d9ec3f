#include "core/durable_io.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include "core/error.h"

namespace fs = std::filesystem;

namespace granary::durable {
namespace {

std::string os_error() {
    return std::strerror(errno);
}

// A descriptor opened only to be fsynced, closed whatever happens.
class SyncHandle {
  public:
    SyncHandle(const fs::path& path, int flags) : fd_(::open(path.c_str(), flags | O_CLOEXEC)) {
        if (fd_ < 0) {
            throw IoError(
                fmt::format("cannot open '{}' to flush it: {}", path.string(), os_error()));
        }
    }
    ~SyncHandle() { ::close(fd_); }
    SyncHandle(const SyncHandle&) = delete;
    SyncHandle& operator=(const SyncHandle&) = delete;
    [[nodiscard]] int fd() const { return fd_; }

  private:
    int fd_;
};

fs::path folder_of(const fs::path& path) {
    const auto parent = path.parent_path();
    return parent.empty() ? fs::path(".") : parent;
}

}  // namespace

void write_all(int fd, const void* data, std::size_t bytes, const fs::path& path) {
    const auto* p = static_cast<const char*>(data);
    while (bytes > 0) {
        const auto w = ::write(fd, p, bytes);
        if (w < 0 && errno == EINTR) {
            continue;
        }
        if (w <= 0) {
            throw IoError(fmt::format("cannot write {} bytes to '{}': {}", bytes, path.string(),
                                      w < 0 ? os_error() : "nothing was written"));
        }
        p += w;
        bytes -= static_cast<std::size_t>(w);
    }
}

void write_all_at(int fd, const void* data, std::size_t bytes, std::uint64_t offset,
                  const fs::path& path) {
    const auto* p = static_cast<const char*>(data);
    while (bytes > 0) {
        const auto w = ::pwrite(fd, p, bytes, static_cast<off_t>(offset));
        if (w < 0 && errno == EINTR) {
            continue;
        }
        if (w <= 0) {
            throw IoError(fmt::format("cannot write {} bytes at byte {} of '{}': {}", bytes, offset,
                                      path.string(), w < 0 ? os_error() : "nothing was written"));
        }
        p += w;
        bytes -= static_cast<std::size_t>(w);
        offset += static_cast<std::uint64_t>(w);
    }
}

void sync_file(int fd, const fs::path& path) {
    if (::fsync(fd) != 0) {
        throw IoError(fmt::format("cannot flush '{}' to disk: {}", path.string(), os_error()));
    }
}

void start_writeback(int fd, const fs::path& path) {
    // Offset 0 and length 0: the whole file. Without a WAIT flag it only queues the writes.
    if (::sync_file_range(fd, 0, 0, SYNC_FILE_RANGE_WRITE) != 0) {
        throw IoError(
            fmt::format("cannot start writing '{}' to disk: {}", path.string(), os_error()));
    }
}

void sync_folder(const fs::path& folder) {
    const SyncHandle dir(folder, O_RDONLY | O_DIRECTORY);
    if (::fsync(dir.fd()) != 0) {
        throw IoError(
            fmt::format("cannot flush folder '{}' to disk: {}", folder.string(), os_error()));
    }
}

void sync_filesystem_of(const fs::path& root) {
    const SyncHandle dir(root, O_RDONLY | O_DIRECTORY);
    if (::syncfs(dir.fd()) != 0) {
        throw IoError(fmt::format("cannot flush '{}' to disk: {}", root.string(), os_error()));
    }
}

void rename_file(const fs::path& from, const fs::path& to) {
    std::error_code ec;
    fs::rename(from, to, ec);
    if (ec) {
        throw IoError(fmt::format("cannot rename '{}' to '{}': {}", from.string(), to.string(),
                                  ec.message()));
    }
}

void rename_durably(const fs::path& from, const fs::path& to) {
    rename_file(from, to);
    // The new name is on disk only once its folder is: until then a crash may undo the rename.
    sync_folder(folder_of(to));
    if (folder_of(from) != folder_of(to)) {
        sync_folder(folder_of(from));
    }
}

}  // namespace granary::durable
