#include "core/staged_file.h"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <memory>
#include <system_error>
#include <vector>

#include "core/error.h"

namespace fs = std::filesystem;

namespace granary {
namespace {

// Process id plus a counter keeps two writers aimed at the same target (in this process or
// another) from sharing a temporary.
fs::path temporary_beside(const fs::path& target, std::string_view tag) {
    static std::atomic<std::uint64_t> serial{0};
    return target.parent_path() / fmt::format(".{}.{}-{}-{}", target.filename().string(), tag,
                                              ::getpid(), serial.fetch_add(1));
}

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};

}  // namespace

StagedFile::StagedFile(fs::path target, std::string_view tag, std::size_t buffer_bytes)
    : target_(std::move(target)), path_(temporary_beside(target_, tag)) {
    file_ = std::fopen(path_.c_str(), "wb");
    if (file_ == nullptr) {
        const int error = errno;
        owns_path_ = false;
        throw IoError(fmt::format("cannot create '{}' (temporary for '{}'): {}", path_.string(),
                                  target_.string(), std::strerror(error)));
    }
    std::setvbuf(file_, nullptr, _IOFBF, buffer_bytes);
}

StagedFile::StagedFile(StagedFile&& other) noexcept
    : target_(std::move(other.target_)),
      path_(std::move(other.path_)),
      file_(other.file_),
      bytes_(other.bytes_),
      owns_path_(other.owns_path_) {
    other.file_ = nullptr;
    other.owns_path_ = false;
}

StagedFile::~StagedFile() {
    discard();
}

void StagedFile::discard() {
    if (file_ != nullptr) {
        std::fclose(file_);
        file_ = nullptr;
    }
    if (owns_path_) {
        std::error_code ec;
        fs::remove(path_, ec);
        owns_path_ = false;
    }
}

void StagedFile::write(const void* data, std::size_t bytes) {
    if (bytes == 0) {
        return;
    }
    if (file_ == nullptr) {
        throw IoError(fmt::format("'{}' is already closed", path_.string()));
    }
    if (std::fwrite(data, 1, bytes, file_) != bytes) {
        throw IoError(fmt::format("cannot write {} bytes at byte {} of '{}': {}", bytes, bytes_,
                                  path_.string(), std::strerror(errno)));
    }
    bytes_ += bytes;
}

void StagedFile::close() {
    if (file_ == nullptr) {
        return;
    }
    const bool flushed = std::fflush(file_) == 0;
    const int error = errno;
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!flushed || !closed) {
        throw IoError(fmt::format("cannot finish writing '{}': {}", path_.string(),
                                  std::strerror(flushed ? errno : error)));
    }
}

void StagedFile::commit() {
    close();
    std::error_code ec;
    fs::rename(path_, target_, ec);
    if (ec) {
        throw IoError(fmt::format("cannot rename '{}' to '{}': {}", path_.string(),
                                  target_.string(), ec.message()));
    }
    owns_path_ = false;
}

void StagedFile::copy_to(StagedFile& out) const {
    const std::unique_ptr<std::FILE, FileCloser> in(std::fopen(path_.c_str(), "rb"));
    if (!in) {
        throw IoError(fmt::format("cannot reopen '{}': {}", path_.string(), std::strerror(errno)));
    }
    // A fixed buffer: copying costs the same memory however large the array is.
    std::vector<char> buffer(std::size_t{1} << 20);
    std::uint64_t copied = 0;
    while (true) {
        const std::size_t got = std::fread(buffer.data(), 1, buffer.size(), in.get());
        out.write(buffer.data(), got);
        copied += got;
        if (got < buffer.size()) {
            break;
        }
    }
    if (std::ferror(in.get()) != 0 || copied != bytes_) {
        throw IoError(
            fmt::format("read back {} of {} bytes from '{}'", copied, bytes_, path_.string()));
    }
}

}  // namespace granary
