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
        // MAP_POPULATE maps the whole file up front: readers go through it once, front to back.
        void* mapped = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
        if (mapped == MAP_FAILED) {
            const int err = errno;
            ::close(fd);
            throw IoError(fmt::format("cannot map '{}': {}", path.string(), std::strerror(err)));
        }
        data = static_cast<const char*>(mapped);
    }
    ::close(fd);
    return std::shared_ptr<const FileBytes>(new FileBytes(path, data, size, size > 0));
}

std::shared_ptr<const FileBytes> FileBytes::from_memory(std::string_view bytes,
                                                        const std::filesystem::path& name) {
    auto f = std::shared_ptr<FileBytes>(new FileBytes(name, "", 0, false));
    f->owned_.assign(bytes);
    f->data_ = f->owned_.data();
    f->size_ = f->owned_.size();
    return f;
}

FileBytes::FileBytes(std::filesystem::path path, const char* data, std::size_t size, bool mapped)
    : path_(std::move(path)), data_(data), size_(size), mapped_(mapped) {}

FileBytes::~FileBytes() {
    if (mapped_) {
        ::munmap(const_cast<char*>(data_), size_);
    }
}

}  // namespace granary::ensight
