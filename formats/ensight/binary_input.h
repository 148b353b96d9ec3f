#pragma once
// Reading EnSight binary items (ensight-format.md §5): 80-byte strings, int32 and float32
// arrays, raw (C binary) or framed by 4-byte record markers (Fortran binary), in either byte
// order. Every read is checked against the bytes that follow; every error is a FormatError
// naming the file and byte offset.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "formats/ensight/ensight_data.h"
#include "formats/ensight/file_bytes.h"

namespace granary::ensight {

/// How a binary file frames its items.
enum class Framing { c_binary, fortran };

/// What the first bytes of a file say about its encoding.
struct Sniffed {
    Encoding encoding = Encoding::ascii;
    /// Known for Fortran files (from the record marker); C binary learns it from a count.
    std::optional<ByteOrder> byte_order;
};

/// Looks at the first 88 bytes: Fortran record markers of 80, or "C Binary" in the first 80.
Sniffed sniff_encoding(const FileBytes& file);

/// A cursor over a binary EnSight file.
class BinaryInput {
  public:
    BinaryInput(std::shared_ptr<const FileBytes> file, Framing framing,
                std::optional<ByteOrder> order, std::size_t offset = 0);

    /// An 80-byte string with NUL and blank padding trimmed from the end.
    std::string string80(std::string_view what);
    /// The next 80-byte string without consuming it; nullopt at the end of the file.
    std::optional<std::string> peek_string80() const;
    std::int32_t int32(std::string_view what);
    /// A count of items of `bytes_per_item` bytes that must follow: checked to be ≥ 0 and to fit
    /// the rest of the file before anything is allocated. Decides the byte order if unknown.
    std::size_t count(std::size_t bytes_per_item, std::string_view what);
    /// Fills `out` from one record (Fortran) or the next bytes (C binary).
    void int32s(std::span<std::int32_t> out, std::string_view what);
    void float32s(std::span<float> out, std::string_view what);
    /// Replaces `out` with `n` values from one record, read straight from the file into `out`
    /// (large arrays bypass the mapping: see FileBytes::copy).
    void read_into(std::vector<float>& out, std::size_t n, std::string_view what);
    void read_into(std::vector<std::int32_t>& out, std::size_t n, std::string_view what);
    /// Skips one item of `bytes` bytes (one record in Fortran).
    void skip(std::size_t bytes, std::string_view what);

    /// Decides an unknown byte order: the order in which the next int32 satisfies `plausible`.
    template <typename Plausible>
    void decide_order(Plausible plausible) {
        if (!order_) {
            const auto [little, big] = peek_both_orders();
            order_ = (!plausible(little) && plausible(big)) ? ByteOrder::big : ByteOrder::little;
        }
    }

    [[nodiscard]] std::size_t offset() const { return pos_; }
    [[nodiscard]] std::size_t bytes_left() const { return file_->size() - pos_; }
    [[nodiscard]] bool at_end() const { return pos_ >= file_->size(); }
    [[nodiscard]] std::optional<ByteOrder> byte_order() const { return order_; }
    [[nodiscard]] const FileBytes& file() const { return *file_; }
    void seek(std::size_t offset) { pos_ = offset; }

    /// Throws a FormatError at the current offset.
    [[noreturn]] void fail(std::string_view what) const;

  private:
    std::pair<std::int32_t, std::int32_t> peek_both_orders() const;
    std::uint32_t raw32_at(std::size_t at) const;
    void begin_record(std::size_t bytes, std::string_view what);
    void end_record(std::size_t bytes, std::string_view what);
    void need(std::size_t bytes, std::string_view what) const;
    template <typename T>
    void read_span(std::span<T> out, std::string_view what);
    template <typename T>
    void read_vector(std::vector<T>& out, std::size_t n, std::string_view what);

    std::shared_ptr<const FileBytes> file_;
    bool fortran_;
    std::optional<ByteOrder> order_;
    std::size_t pos_;
};

}  // namespace granary::ensight
