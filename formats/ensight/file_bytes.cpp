#include "formats/ensight/file_bytes.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.h"

namespace granary::ensight {

std::shared_ptr<const FileBytes> FileBytes::open(const std::filesystem::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        throw IoError(fmt::format("cannot open '{}': {}", path.string(), std::strerror(errno)));
    }
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(fd);
        throw IoError(fmt::format("'{}' is not a regular file", path.string()));
    }
    const auto size = static_cast<std::size_t>(st.st_size);
    const char* data = "";
    if (size > 0) {
        void* mapped = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
        if (mapped == MAP_FAILED) {
            const int err = errno;
            ::close(fd);
            throw IoError(fmt::format("cannot map '{}': {}", path.string(), std::strerror(err)));
        }
        data = static_cast<const char*>(mapped);
    }
    ::close(fd);
    return std::shared_ptr<const FileBytes>(new FileBytes(path, data, size));
}

FileBytes::FileBytes(std::filesystem::path path, const char* data, std::size_t size)
    : path_(std::move(path)), data_(data), size_(size) {}

FileBytes::~FileBytes() {
    if (size_ > 0) {
        ::munmap(const_cast<char*>(data_), size_);
    }
}

}  // namespace granary::ensight
