#include "formats/ensight/record_writer.h"

#include <fmt/format.h>

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "core/error.h"

namespace granary::ensight {

// Written in 1 MiB pieces: EnSight files are written once, front to back.
OutputFile::OutputFile(const std::filesystem::path& path) : file_(path, "partial", 1 << 20) {}

RecordWriter::RecordWriter(OutputFile& out, Encoding encoding, ByteOrder order)
    : out_(out),
      fortran_(encoding == Encoding::fortran_binary),
      swap_((order == ByteOrder::big) != (std::endian::native == std::endian::big)) {
    if (encoding == Encoding::ascii) {
        throw ValueError("RecordWriter is for binary encodings only");
    }
}

void RecordWriter::begin_record(std::uint64_t bytes) {
    if (!fortran_) {
        return;
    }
    if (bytes > static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max())) {
        throw ValueError(
            fmt::format("a Fortran record of {} bytes does not fit a 4-byte record marker in '{}'",
                        bytes, out_.path().string()));
    }
    const auto marker = static_cast<std::int32_t>(bytes);
    raw_values(std::span<const std::int32_t>(&marker, 1));
}

void RecordWriter::end_record(std::uint64_t bytes) {
    if (fortran_) {
        const auto marker = static_cast<std::int32_t>(bytes);
        raw_values(std::span<const std::int32_t>(&marker, 1));
    }
}

template <typename T>
void RecordWriter::raw_values(std::span<const T> values) {
    static_assert(sizeof(T) == 4);
    if (!swap_) {
        out_.write(values.data(), values.size_bytes());
        return;
    }
    // Swap through a bounded scratch buffer so memory stays small for any array size.
    constexpr std::size_t kChunk = 1 << 14;
    std::array<std::uint32_t, kChunk> scratch{};
    for (std::size_t begin = 0; begin < values.size(); begin += kChunk) {
        const std::size_t n = std::min(kChunk, values.size() - begin);
        std::memcpy(scratch.data(), values.data() + begin, n * 4);
        for (std::size_t i = 0; i < n; ++i) {
            scratch[i] = __builtin_bswap32(scratch[i]);
        }
        out_.write(scratch.data(), n * 4);
    }
}

void RecordWriter::string80(std::string_view text) {
    if (text.size() > 80) {
        throw ValueError(fmt::format("string '{}' is longer than EnSight's 80 bytes", text));
    }
    std::array<char, 80> field{};
    std::memcpy(field.data(), text.data(), text.size());
    begin_record(80);
    out_.write(field.data(), field.size());
    end_record(80);
}

void RecordWriter::int32(std::int32_t value) {
    int32s(std::span<const std::int32_t>(&value, 1));
}

void RecordWriter::int32s(std::span<const std::int32_t> values) {
    begin_record(values.size_bytes());
    raw_values(values);
    end_record(values.size_bytes());
}

void RecordWriter::float32s(std::span<const float> values) {
    begin_record(values.size_bytes());
    raw_values(values);
    end_record(values.size_bytes());
}

AsciiWriter::AsciiWriter(OutputFile& out) : out_(out) {
    buffer_.reserve(1 << 20);
}

AsciiWriter::~AsciiWriter() = default;

void AsciiWriter::line(std::string_view text) {
    if (text.size() > 79) {
        throw ValueError(fmt::format("line '{}' is longer than EnSight's 79 characters", text));
    }
    buffer_.append(text);
    end_line();
}

void AsciiWriter::int_field(std::int64_t value, int width) {
    std::array<char, 24> digits{};
    const auto [end, ec] = std::to_chars(digits.data(), digits.data() + digits.size(), value);
    const auto n = static_cast<int>(end - digits.data());
    if (n > width) {
        throw ValueError(fmt::format("integer {} does not fit the {}-column field of '{}'", value,
                                     width, out_.path().string()));
    }
    buffer_.append(static_cast<std::size_t>(width - n), ' ');
    buffer_.append(digits.data(), static_cast<std::size_t>(n));
}

void AsciiWriter::float_field(float value) {
    if (!std::isfinite(value)) {
        throw ValueError(fmt::format("non-finite value {} cannot be written to '{}'", value,
                                     out_.path().string()));
    }
    std::array<char, 24> text{};
    const auto [end, ec] = std::to_chars(text.data(), text.data() + text.size(), value,
                                         std::chars_format::scientific, 5);
    const auto n = static_cast<int>(end - text.data());
    if (n < 12) {
        buffer_.append(static_cast<std::size_t>(12 - n), ' ');
    }
    buffer_.append(text.data(), static_cast<std::size_t>(n));
}

void AsciiWriter::end_line() {
    buffer_.push_back('\n');
    if (buffer_.size() > (1u << 20)) {
        flush();
    }
}

void AsciiWriter::flush() {
    out_.write(buffer_.data(), buffer_.size());
    buffer_.clear();
}

}  // namespace granary::ensight
