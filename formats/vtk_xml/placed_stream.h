#pragma once
// Bytes streamed to a fixed place in a staged file: collected in a buffer and written at their
// offset (pwrite) whenever it fills, so that several arrays of one file can each be filled in
// small pieces, in any interleaving, straight where they belong.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/staged_file.h"

namespace granary::vtk_xml {

class PlacedStream {
  public:
    /// A stream whose first byte goes at `offset` of the file; `buffer_bytes` > 0.
    PlacedStream(std::uint64_t offset, std::size_t buffer_bytes);

    /// Appends `bytes` after what was appended so far.
    void write(StagedFile& file, const void* data, std::size_t bytes);
    /// Writes what is buffered.
    void flush(StagedFile& file);

    /// Bytes appended so far (written or buffered).
    [[nodiscard]] std::uint64_t size() const { return written_ + buffered_; }
    /// The file offset just past the last byte appended.
    [[nodiscard]] std::uint64_t end() const { return offset_ + size(); }

  private:
    std::uint64_t offset_;
    std::uint64_t written_ = 0;
    std::vector<char> buffer_;
    std::size_t buffered_ = 0;
};

}  // namespace granary::vtk_xml
