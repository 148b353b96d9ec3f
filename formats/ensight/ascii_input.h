#pragma once
// Reading EnSight ASCII files line by line with fixed-width fields (ensight-format.md §3.1, §8):
// fields may touch ("      21-0.82041E-10", "0.00000e+0006.00000e+000"), so numbers are cut
// by columns, with a whitespace fallback for writers that ignore the widths. Every error is a
// FormatError naming the file and line.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>

#include "formats/ensight/file_bytes.h"
#include "formats/ensight/number_field.h"

namespace granary::ensight {

/// Splits a node or particle line, `[id] x y z` (id %8d, coordinates %12.5e), right-trimmed,
/// into `id` (when `has_id`) and `xyz`. Tries the columns, then blanks, then an id in its
/// columns (or wider, counted from the right) before coordinates in columns or between blanks:
/// "       2-1.10836-02 1.50000-03 6.93537-03" and "       21-0.82041E-10..." both read.
bool split_node_line(std::string_view body, bool has_id, std::int32_t& id, std::span<float, 3> xyz);

/// A cursor over the lines of an ASCII EnSight file.
class AsciiInput {
  public:
    explicit AsciiInput(std::shared_ptr<const FileBytes> file, std::size_t offset = 0,
                        std::size_t first_line = 1);

    /// The next line without its line end (LF or CR-LF); fails naming `what` at the end.
    std::string_view line(std::string_view what);
    /// The next line without consuming it; nullopt at the end.
    [[nodiscard]] std::optional<std::string_view> peek_line() const;
    [[nodiscard]] bool at_end() const { return pos_ >= file_->size(); }
    /// 1-based number of the line last returned by line().
    [[nodiscard]] std::size_t line_number() const { return line_; }
    [[nodiscard]] std::size_t offset() const { return pos_; }
    [[nodiscard]] const FileBytes& file() const { return *file_; }

    /// A line holding one integer (a count), checked to be ≥ 0 and ≤ `limit`.
    std::size_t count_line(std::size_t limit, std::string_view what);
    /// Reads `out.size()` floats laid out `per_line` to a line in `width`-column fields.
    void floats(std::span<float> out, int per_line, int width, std::string_view what);
    /// Reads `out.size()` integers laid out `per_line` to a line in `width`-column fields.
    void ints(std::span<std::int32_t> out, int per_line, int width, std::string_view what);
    /// Splits one line into `out.size()` floats: by `width` columns, else by blanks.
    void split_floats(std::string_view text, std::span<float> out, int width,
                      std::string_view what) const;
    /// Splits one line into `out.size()` integers: by `width` columns, else by blanks.
    void split_ints(std::string_view text, std::span<std::int32_t> out, int width,
                    std::string_view what) const;

    /// Throws a FormatError at the current line.
    [[noreturn]] void fail(std::string_view what) const;

  private:
    std::shared_ptr<const FileBytes> file_;
    std::size_t pos_;
    std::size_t line_;
};

}  // namespace granary::ensight
