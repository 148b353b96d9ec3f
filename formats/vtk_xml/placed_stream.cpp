#include "formats/vtk_xml/placed_stream.h"

#include <cstring>

namespace granary::vtk_xml {

PlacedStream::PlacedStream(std::uint64_t offset, std::size_t buffer_bytes)
    : offset_(offset), buffer_(buffer_bytes) {}

void PlacedStream::write(StagedFile& file, const void* data, std::size_t bytes) {
    if (buffered_ + bytes > buffer_.size()) {
        flush(file);
    }
    if (bytes >= buffer_.size()) {
        // Large pieces go straight to the file: copying them through the buffer gains nothing.
        file.write_at(offset_ + written_, data, bytes);
        written_ += bytes;
        return;
    }
    std::memcpy(buffer_.data() + buffered_, data, bytes);
    buffered_ += bytes;
}

void PlacedStream::flush(StagedFile& file) {
    if (buffered_ == 0) {
        return;
    }
    file.write_at(offset_ + written_, buffer_.data(), buffered_);
    written_ += buffered_;
    buffered_ = 0;
}

}  // namespace granary::vtk_xml
