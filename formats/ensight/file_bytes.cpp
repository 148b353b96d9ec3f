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
            ::close(fd);  // only on failure: a mapped file keeps its descriptor for copy()
            throw IoError(fmt::format("cannot map '{}': {}", path.string(), std::strerror(err)));
        }
        data = static_cast<const char*>(mapped);
    }
    return std::shared_ptr<const FileBytes>(new FileBytes(path, data, size, size > 0, fd));
}

std::shared_ptr<const FileBytes> FileBytes::from_memory(std::string_view bytes,
                                                        const std::filesystem::path& name) {
    auto f = std::shared_ptr<FileBytes>(new FileBytes(name, "", 0, false, -1));
    f->owned_.assign(bytes);
    f->data_ = f->owned_.data();
    f->size_ = f->owned_.size();
    return f;
}

FileBytes::FileBytes(std::filesystem::path path, const char* data, std::size_t size, bool mapped,
                     int fd)
    : path_(std::move(path)), data_(data), size_(size), mapped_(mapped), fd_(fd) {}

void FileBytes::copy(std::size_t offset, void* dest, std::size_t bytes) const {
    constexpr std::size_t kThroughDescriptor = 1 << 16;
    auto* out = static_cast<char*>(dest);
    if (fd_ >= 0 && bytes >= kThroughDescriptor) {
        std::size_t done = 0;
        while (done < bytes) {
            const auto n =
                ::pread(fd_, out + done, bytes - done, static_cast<off_t>(offset + done));
            if (n <= 0) {
                break;  // fall back to the mapping for whatever is left
            }
            done += static_cast<std::size_t>(n);
        }
        if (done == bytes) {
            return;
        }
        std::memcpy(out + done, data_ + offset + done, bytes - done);
        return;
    }
    if (bytes > 0) {
        std::memcpy(out, data_ + offset, bytes);
    }
}

FileBytes::~FileBytes() {
    if (fd_ >= 0) {
        ::close(fd_);
    }
    if (mapped_) {
        ::munmap(const_cast<char*>(data_), size_);
    }
}

}  // namespace granary::ensight
