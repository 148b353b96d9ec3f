#include "core/error.h"

#include <fmt/format.h>

namespace granary {

Error::Error(const std::string& what) : std::runtime_error(what) {}

Error& Error::add_context(std::string context) {
    context_.push_back(std::move(context));
    return *this;
}

std::string Error::full_message() const {
    std::string out;
    for (auto it = context_.rbegin(); it != context_.rend(); ++it) {
        out += *it;
        out += ": ";
    }
    out += what();
    return out;
}

namespace {
std::string locate(const std::string& file, std::optional<std::uint64_t> line,
                   std::optional<std::uint64_t> byte_offset, const std::string& what) {
    std::string where = file;
    if (line) {
        where += fmt::format(", line {}", *line);
    }
    if (byte_offset) {
        where += fmt::format(", byte {}", *byte_offset);
    }
    return fmt::format("{}: {}", where, what);
}
}  // namespace

FormatError::FormatError(const std::string& file, std::optional<std::uint64_t> line,
                         std::optional<std::uint64_t> byte_offset, const std::string& what)
    : Error(locate(file, line, byte_offset, what)) {}

}  // namespace granary
