#pragma once
// Granary's exception types. Library code throws these and never exits; only tools/ catches
// them and turns them into a message and an exit code.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace granary {

/// Base of every Granary exception: a message plus context gathered as it rises.
class Error : public std::runtime_error {
  public:
    explicit Error(const std::string& what);

    /// Adds an outer context line ("writing step 12 of blender.case").
    Error& add_context(std::string context);
    /// The innermost message followed by the contexts, outermost first.
    [[nodiscard]] std::string full_message() const;
    [[nodiscard]] const std::vector<std::string>& context() const { return context_; }

  private:
    std::vector<std::string> context_;
};

/// A file could not be opened, read, written or renamed.
class IoError : public Error {
  public:
    using Error::Error;
};

/// A file's contents do not follow its format; says where (file, line or byte offset).
class FormatError : public Error {
  public:
    FormatError(const std::string& file, std::optional<std::uint64_t> line,
                std::optional<std::uint64_t> byte_offset, const std::string& what);
};

/// A value given by a caller or user is out of range or inconsistent.
class ValueError : public Error {
  public:
    using Error::Error;
};

/// Runs `body`; if it throws a granary::Error, adds `context` and rethrows.
template <typename Body>
auto with_context(const std::string& context, Body&& body) -> decltype(body()) {
    try {
        return body();
    } catch (Error& e) {
        e.add_context(context);
        throw;
    }
}

}  // namespace granary
