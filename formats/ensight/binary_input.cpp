#include "formats/ensight/binary_input.h"

#include "core/huge_pages.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>
#include <type_traits>

#include "core/error.h"

namespace granary::ensight {
namespace {

std::uint32_t load32(const char* p, ByteOrder order) {
    std::uint32_t v = 0;
    std::memcpy(&v, p, 4);
    const bool native_big = std::endian::native == std::endian::big;
    if ((order == ByteOrder::big) != native_big) {
        v = __builtin_bswap32(v);
    }
    return v;
}

std::string trimmed(const char* p, std::size_t n) {
    std::string s(p, n);
    const auto end = s.find_first_of('\0');
    if (end != std::string::npos) {
        s.resize(end);
    }
    const auto last = s.find_last_not_of(" \t\r\n");
    return last == std::string::npos ? std::string() : s.substr(0, last + 1);
}

bool is_binary_banner(std::string_view text) {
    // "C Binary", any case for "binary" (VisIt once refused lower case).
    std::string lower(text.substr(0, std::min<std::size_t>(text.size(), 80)));
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return lower.rfind("c binary", 0) == 0;
}

}  // namespace

Sniffed sniff_encoding(const FileBytes& file) {
    if (file.size() >= 88) {
        for (const auto order : {ByteOrder::little, ByteOrder::big}) {
            if (load32(file.data(), order) == 80 && load32(file.data() + 84, order) == 80) {
                return {Encoding::fortran_binary, order};
            }
        }
    }
    if (file.size() >= 8 && is_binary_banner(file.view().substr(0, 80))) {
        return {Encoding::c_binary, std::nullopt};
    }
    return {Encoding::ascii, std::nullopt};
}

BinaryInput::BinaryInput(std::shared_ptr<const FileBytes> file, Framing framing,
                         std::optional<ByteOrder> order, std::size_t offset)
    : file_(std::move(file)), fortran_(framing == Framing::fortran), order_(order), pos_(offset) {}

void BinaryInput::fail(std::string_view what) const {
    throw FormatError(file_->path().string(), std::nullopt, pos_, std::string(what));
}

void BinaryInput::need(std::size_t bytes, std::string_view what) const {
    if (bytes > bytes_left()) {
        fail(fmt::format("expected {} ({} bytes) but only {} bytes are left", what, bytes,
                         bytes_left()));
    }
}

std::uint32_t BinaryInput::raw32_at(std::size_t at) const {
    return load32(file_->data() + at, order_.value_or(ByteOrder::little));
}

std::pair<std::int32_t, std::int32_t> BinaryInput::peek_both_orders() const {
    const std::size_t at = pos_ + (fortran_ ? 4 : 0);
    if (at + 4 > file_->size()) {
        return {-1, -1};
    }
    return {static_cast<std::int32_t>(load32(file_->data() + at, ByteOrder::little)),
            static_cast<std::int32_t>(load32(file_->data() + at, ByteOrder::big))};
}

void BinaryInput::begin_record(std::size_t bytes, std::string_view what) {
    if (!fortran_) {
        return;
    }
    need(4, fmt::format("the Fortran record marker before {}", what));
    const auto marker = raw32_at(pos_);
    if (marker != bytes) {
        fail(fmt::format("Fortran record of {} bytes where {} ({} bytes) was expected", marker,
                         what, bytes));
    }
    pos_ += 4;
}

void BinaryInput::end_record(std::size_t bytes, std::string_view what) {
    if (!fortran_) {
        return;
    }
    need(4, fmt::format("the Fortran record marker after {}", what));
    if (raw32_at(pos_) != bytes) {
        fail(fmt::format("Fortran record marker after {} does not match its length {}", what,
                         bytes));
    }
    pos_ += 4;
}

std::string BinaryInput::string80(std::string_view what) {
    begin_record(80, what);
    need(80, what);
    auto s = trimmed(file_->data() + pos_, 80);
    pos_ += 80;
    end_record(80, what);
    return s;
}

std::optional<std::string> BinaryInput::peek_string80() const {
    const std::size_t at = pos_ + (fortran_ ? 4 : 0);
    if (at + 80 > file_->size()) {
        return std::nullopt;
    }
    return trimmed(file_->data() + at, 80);
}

std::int32_t BinaryInput::int32(std::string_view what) {
    std::int32_t v = 0;
    int32s(std::span<std::int32_t>(&v, 1), what);
    return v;
}

std::size_t BinaryInput::count(std::size_t bytes_per_item, std::string_view what) {
    const std::size_t framing = fortran_ ? 16 : 0;  // markers around the count and the data
    if (!order_) {
        // A count read in the wrong order is almost always huge or negative; when both orders
        // fit the file (small counts in a large file), the smaller reading is the right one.
        const auto [little, big] = peek_both_orders();
        auto fits = [&](std::int32_t v) {
            return v >= 0 &&
                   static_cast<std::uint64_t>(v) * bytes_per_item + framing <= bytes_left();
        };
        // A count that reads the same both ways (0, for one) says nothing: decide later.
        if (little != big) {
            const bool big_wins = fits(big) && (!fits(little) || big < little);
            order_ = big_wins ? ByteOrder::big : ByteOrder::little;
        }
    }
    const auto at = pos_;
    const std::int32_t n = int32(what);
    if (n < 0) {
        pos_ = at;
        fail(fmt::format("{} is negative ({})", what, n));
    }
    if (static_cast<std::uint64_t>(n) * bytes_per_item > bytes_left()) {
        pos_ = at;
        fail(fmt::format("{} is {}, which needs {} bytes, but only {} bytes follow", what, n,
                         static_cast<std::uint64_t>(n) * bytes_per_item, bytes_left()));
    }
    return static_cast<std::size_t>(n);
}

template <typename T>
void BinaryInput::read_span(std::span<T> out, std::string_view what) {
    static_assert(sizeof(T) == 4 && (std::is_integral_v<T> || std::numeric_limits<T>::is_iec559));
    const std::size_t bytes = out.size_bytes();
    begin_record(bytes, what);
    need(bytes, what);
    file_->copy(pos_, out.data(), bytes);
    if (order_.value_or(ByteOrder::little) !=
        (std::endian::native == std::endian::big ? ByteOrder::big : ByteOrder::little)) {
        for (auto& v : out) {
            v = std::bit_cast<T>(__builtin_bswap32(std::bit_cast<std::uint32_t>(v)));
        }
    }
    pos_ += bytes;
    end_record(bytes, what);
}

void BinaryInput::int32s(std::span<std::int32_t> out, std::string_view what) {
    read_span(out, what);
}

void BinaryInput::float32s(std::span<float> out, std::string_view what) {
    read_span(out, what);
}

template <typename T>
void BinaryInput::read_vector(std::vector<T>& out, std::size_t n, std::string_view what) {
    // Checked before the vector grows, so a bad count never allocates.
    need(n * 4 + (fortran_ ? 8 : 0), what);
    resize_large(out, n);
    read_span(std::span<T>(out), what);
}

void BinaryInput::read_into(std::vector<float>& out, std::size_t n, std::string_view what) {
    read_vector(out, n, what);
}

void BinaryInput::read_into(std::vector<std::int32_t>& out, std::size_t n, std::string_view what) {
    read_vector(out, n, what);
}

void BinaryInput::skip(std::size_t bytes, std::string_view what) {
    begin_record(bytes, what);
    need(bytes, what);
    pos_ += bytes;
    end_record(bytes, what);
}

}  // namespace granary::ensight
