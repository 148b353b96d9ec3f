#pragma once
// Opening one step of a geometry, measured or variable file (step_source.h): the checks on the
// source, the byte order a Fortran file's first record marker gives, a UTF-8 byte-order mark,
// the "C Binary"/"Fortran Binary" banner and the BEGIN TIME STEP marker are dealt with here, once
// for every reader (ensight-format.md §2.8, §5).

#include <string_view>

#include "formats/ensight/ascii_input.h"
#include "formats/ensight/binary_input.h"
#include "formats/ensight/step_source.h"

namespace granary::ensight {

/// Throws ValueError (naming `reader`) when the source has no file, FormatError when it starts
/// beyond the end of its file.
void check_step_source(const StepSource& source, std::string_view reader);

/// An ASCII cursor at the step's first content line; `in_step` tells whether a BEGIN TIME STEP
/// marker was passed (so END TIME STEP must close the step).
AsciiInput open_ascii_step(const StepSource& source, bool& in_step);
/// A binary cursor past the banner and BEGIN TIME STEP; `in_step` as above.
BinaryInput open_binary_step(const StepSource& source, bool& in_step);

/// Whether a line or 80-byte string is END TIME STEP / BEGIN TIME STEP / a binary banner
/// (blanks around and letter case do not matter).
bool is_end_step(std::string_view text);
bool is_begin_step(std::string_view text);
bool is_banner(std::string_view text);

}  // namespace granary::ensight
