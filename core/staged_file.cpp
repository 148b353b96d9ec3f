#include "core/staged_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <system_error>

#include "core/durable_io.h"
#include "core/error.h"
#include "core/staging_registry.h"

namespace fs = std::filesystem;

namespace granary {
namespace {

// Process id plus a counter keeps two writers aimed at the same target (in this process or
// another) from sharing a temporary; the process id also tells a later run whether the
// writer is gone (stale_staging.h).
fs::path temporary_beside(const fs::path& target, std::string_view tag) {
    static std::atomic<std::uint64_t> serial{0};
    return target.parent_path() / fmt::format(".{}.{}-{}-{}", target.filename().string(), tag,
                                              ::getpid(), serial.fetch_add(1));
}

}  // namespace

StagedFile::StagedFile(fs::path target, std::string_view tag, std::size_t buffer_bytes)
    : target_(std::move(target)), path_(temporary_beside(target_, tag)), buffer_(buffer_bytes) {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd_ < 0) {
        const int error = errno;
        owns_path_ = false;
        throw IoError(fmt::format("cannot create '{}' (temporary for '{}'): {}", path_.string(),
                                  target_.string(), std::strerror(error)));
    }
}

StagedFile::StagedFile(StagedFile&& other) noexcept
    : target_(std::move(other.target_)),
      path_(std::move(other.path_)),
      fd_(other.fd_),
      buffer_(std::move(other.buffer_)),
      buffered_(other.buffered_),
      bytes_(other.bytes_),
      owns_path_(other.owns_path_) {
    other.fd_ = -1;
    other.buffered_ = 0;
    other.owns_path_ = false;
}

StagedFile::~StagedFile() {
    discard();
}

void StagedFile::discard() {
    if (fd_ >= 0) {
        ::close(fd_);
        fd_ = -1;
    }
    buffered_ = 0;
    if (owns_path_) {
        std::error_code ec;
        fs::remove(path_, ec);
        owns_path_ = false;
    }
}

void StagedFile::require_open() const {
    if (fd_ < 0) {
        throw IoError(fmt::format("'{}' is already closed", path_.string()));
    }
}

void StagedFile::flush_buffer() {
    if (buffered_ > 0) {
        durable::write_all(fd_, buffer_.data(), buffered_, path_);
        buffered_ = 0;
    }
}

void StagedFile::write(const void* data, std::size_t bytes) {
    if (bytes == 0) {
        return;
    }
    require_open();
    if (buffered_ + bytes > buffer_.size()) {
        flush_buffer();
    }
    if (bytes >= buffer_.size()) {
        // Large pieces go straight to the file: copying them through the buffer gains nothing.
        durable::write_all(fd_, data, bytes, path_);
    } else {
        std::memcpy(buffer_.data() + buffered_, data, bytes);
        buffered_ += bytes;
    }
    bytes_ += bytes;
}

void StagedFile::write_at(std::uint64_t offset, const void* data, std::size_t bytes) {
    require_open();
    flush_buffer();
    durable::write_all_at(fd_, data, bytes, offset, path_);
}

void StagedFile::start_writeback() {
    require_open();
    flush_buffer();
    durable::start_writeback(fd_, path_);
}

void StagedFile::close() {
    if (fd_ < 0) {
        return;
    }
    try {
        flush_buffer();
    } catch (const IoError&) {
        ::close(fd_);
        fd_ = -1;
        throw;
    }
    const int closed = ::close(fd_);
    fd_ = -1;
    if (closed != 0) {
        throw IoError(
            fmt::format("cannot finish writing '{}': {}", path_.string(), std::strerror(errno)));
    }
}

void StagedFile::reopen() {
    if (fd_ >= 0) {
        return;
    }
    fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd_ < 0) {
        const int error = errno;
        throw IoError(fmt::format("cannot reopen '{}' (temporary for '{}'): {}", path_.string(),
                                  target_.string(), std::strerror(error)));
    }
}

void StagedFile::commit() {
    require_open();
    flush_buffer();
    if (staging::inside_registered_folder(target_)) {
        // Invisible until its staging folder is committed, which flushes it with the rest.
        close();
        durable::rename_file(path_, target_);
    } else {
        // On disk before the rename, so a crash never leaves the final name with missing data.
        durable::sync_file(fd_, path_);
        close();
        durable::rename_durably(path_, target_);
    }
    owns_path_ = false;
}

}  // namespace granary
