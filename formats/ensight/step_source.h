#pragma once
// Where one step of one data file lies: a whole file, or one BEGIN TIME STEP … END TIME STEP
// block of a single-file transient file (ensight-format.md §2.8).

#include <cstddef>
#include <memory>
#include <optional>

#include "formats/ensight/ensight_data.h"
#include "formats/ensight/file_bytes.h"

namespace granary::ensight {

/// The bytes a reader starts from. Readers skip a leading "C Binary"/"Fortran Binary" banner
/// and a "BEGIN TIME STEP" marker when present, and stop at "END TIME STEP".
struct StepSource {
    std::shared_ptr<const FileBytes> file;
    /// Byte where this step's content (or its banner / BEGIN TIME STEP marker) starts.
    std::size_t offset = 0;
    /// ASCII: the line number at `offset` (1 for the start of the file).
    std::size_t first_line = 1;
    Encoding encoding = Encoding::ascii;
    /// Known for Fortran files and once learned from a geometry file; else detected.
    std::optional<ByteOrder> byte_order;
};

}  // namespace granary::ensight
