#include "formats/ensight/step_cursor.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>

#include "core/error.h"

namespace granary::ensight {
namespace {

std::string_view trim(std::string_view s) {
    const auto first = s.find_first_not_of(" \t\r\n");
    if (first == std::string_view::npos) {
        return {};
    }
    return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}

bool iequals(std::string_view a, std::string_view b) {
    auto lower = [](char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c + 32) : c; };
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(),
                                              [&](char x, char y) { return lower(x) == lower(y); });
}

bool istarts_with(std::string_view s, std::string_view prefix) {
    return s.size() >= prefix.size() && iequals(s.substr(0, prefix.size()), prefix);
}

// A Fortran step starts with an 80-byte string record, so its first marker, 80, gives the byte
// order; C binary learns it later from a count.
std::optional<ByteOrder> first_marker_order(const StepSource& s) {
    if (s.byte_order || s.encoding != Encoding::fortran_binary) {
        return s.byte_order;
    }
    if (s.file->size() - s.offset < 4) {
        return std::nullopt;
    }
    unsigned char b[4];
    std::memcpy(b, s.file->data() + s.offset, 4);
    if (b[0] == 80 && b[1] == 0 && b[2] == 0 && b[3] == 0) {
        return ByteOrder::little;
    }
    if (b[3] == 80 && b[0] == 0 && b[1] == 0 && b[2] == 0) {
        return ByteOrder::big;
    }
    return std::nullopt;
}

}  // namespace

bool is_end_step(std::string_view text) {
    return iequals(trim(text), "END TIME STEP");
}

bool is_begin_step(std::string_view text) {
    return iequals(trim(text), "BEGIN TIME STEP");
}

bool is_banner(std::string_view text) {
    text = trim(text);
    return istarts_with(text, "c binary") || istarts_with(text, "fortran binary");
}

void check_step_source(const StepSource& source, std::string_view reader) {
    if (!source.file) {
        throw ValueError(fmt::format("{}: the step source has no file", reader));
    }
    if (source.offset > source.file->size()) {
        throw FormatError(source.file->path().string(), std::nullopt, source.offset,
                          fmt::format("the step starts beyond the end of the file ({} bytes)",
                                      source.file->size()));
    }
}

AsciiInput open_ascii_step(const StepSource& source, bool& in_step) {
    // Editors on Windows put a byte-order mark before the first line.
    const bool bom = source.offset == 0 && source.file->view().substr(0, 3) == "\xEF\xBB\xBF";
    AsciiInput in(source.file, bom ? 3 : source.offset,
                  std::max<std::size_t>(source.first_line, 1));
    const auto first = in.peek_line();
    in_step = first && is_begin_step(*first);
    if (in_step) {
        in.line("BEGIN TIME STEP");
    }
    return in;
}

BinaryInput open_binary_step(const StepSource& source, bool& in_step) {
    const auto framing =
        source.encoding == Encoding::fortran_binary ? Framing::fortran : Framing::c_binary;
    BinaryInput in(source.file, framing, first_marker_order(source), source.offset);
    auto first = in.peek_string80();
    if (first && is_banner(*first)) {
        in.string80("the binary banner");
        first = in.peek_string80();
    }
    in_step = first && is_begin_step(*first);
    if (in_step) {
        in.string80("BEGIN TIME STEP");
    }
    return in;
}

}  // namespace granary::ensight
