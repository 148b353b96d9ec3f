#include "core/file_lock.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <cstring>

#include "core/durable_io.h"
#include "core/error.h"

namespace fs = std::filesystem;

namespace granary {
namespace {

std::string os_error() {
    return std::strerror(errno);
}

// flock on `fd`; false if another process holds it and `wait` is false.
bool lock(int fd, bool wait, const fs::path& path) {
    while (::flock(fd, LOCK_EX | (wait ? 0 : LOCK_NB)) != 0) {
        if (errno == EWOULDBLOCK && !wait) {
            return false;
        }
        if (errno != EINTR) {
            throw IoError(fmt::format("cannot lock '{}': {}", path.string(), os_error()));
        }
    }
    return true;
}

// Whether `fd` is still the file named `path`: a lock taken on a file that was removed or
// replaced (its folder moved aside by a --force) while this process waited guards nothing.
bool still_named(int fd, const fs::path& path) {
    struct stat held {};
    struct stat named {};
    return ::fstat(fd, &held) == 0 && ::stat(path.c_str(), &named) == 0 &&
           held.st_dev == named.st_dev && held.st_ino == named.st_ino;
}

void write_holder(int fd, const fs::path& path) {
    const auto text = fmt::format("{}\n", ::getpid());
    if (::ftruncate(fd, 0) != 0) {
        throw IoError(fmt::format("cannot write '{}': {}", path.string(), os_error()));
    }
    durable::write_all_at(fd, text.data(), text.size(), 0, path);
}

}  // namespace

std::optional<FileLock> FileLock::acquire(const fs::path& path, bool wait) {
    while (true) {
        const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
        if (fd < 0) {
            throw IoError(fmt::format("cannot open lock file '{}': {}", path.string(), os_error()));
        }
        FileLock held(path, fd);  // closes the descriptor on every way out
        if (!lock(fd, wait, path)) {
            return std::nullopt;
        }
        if (still_named(fd, path)) {
            write_holder(fd, path);
            return held;
        }
    }
}

std::int64_t FileLock::holder(const fs::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        return 0;
    }
    std::array<char, 32> text{};
    const auto got = ::pread(fd, text.data(), text.size() - 1, 0);
    ::close(fd);
    std::int64_t pid = 0;
    if (got > 0) {
        std::from_chars(text.data(), text.data() + got, pid);
    }
    return pid;
}

FileLock::FileLock(FileLock&& other) noexcept : path_(std::move(other.path_)), fd_(other.fd_) {
    other.fd_ = -1;
}

FileLock& FileLock::operator=(FileLock&& other) noexcept {
    if (this != &other) {
        if (fd_ >= 0) {
            ::close(fd_);
        }
        path_ = std::move(other.path_);
        fd_ = other.fd_;
        other.fd_ = -1;
    }
    return *this;
}

FileLock::~FileLock() {
    if (fd_ >= 0) {
        ::close(fd_);  // releases the lock
    }
}

}  // namespace granary
