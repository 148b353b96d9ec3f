#pragma once
// Low-level output for EnSight files: a checked output file, binary records (C binary is raw
// bytes, Fortran binary frames every write with 4-byte length markers) in either byte order,
// and fixed-width ASCII fields.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "core/staged_file.h"
#include "formats/ensight/ensight_data.h"

namespace granary::ensight {

/// An EnSight output file: staged beside its name and committed (on disk, under its name) by
/// close(), so a failure never leaves a partial file under the final name. Every failure throws
/// IoError naming the file.
class OutputFile {
  public:
    explicit OutputFile(const std::filesystem::path& path);

    void write(const void* data, std::size_t bytes) { file_.write(data, bytes); }
    /// Commits the file under its name; throws if the data did not reach the disk.
    void close() { file_.commit(); }
    [[nodiscard]] const std::filesystem::path& path() const { return file_.target(); }
    [[nodiscard]] std::uint64_t bytes_written() const { return file_.bytes_written(); }

  private:
    StagedFile file_;
};

/// Writes binary EnSight items; each call is one Fortran record when the encoding is Fortran.
class RecordWriter {
  public:
    RecordWriter(OutputFile& out, Encoding encoding, ByteOrder order);

    /// An 80-byte string, NUL padded; longer text is an error.
    void string80(std::string_view text);
    void int32(std::int32_t value);
    void int32s(std::span<const std::int32_t> values);
    void float32s(std::span<const float> values);

  private:
    void begin_record(std::uint64_t bytes);
    void end_record(std::uint64_t bytes);
    template <typename T>
    void raw_values(std::span<const T> values);

    OutputFile& out_;
    bool fortran_;
    bool swap_;
};

/// Buffers fixed-width ASCII fields and writes them to an OutputFile in large pieces.
class AsciiWriter {
  public:
    explicit AsciiWriter(OutputFile& out);
    ~AsciiWriter();
    AsciiWriter(const AsciiWriter&) = delete;
    AsciiWriter& operator=(const AsciiWriter&) = delete;

    /// A whole line of text (at most 79 characters, as EnSight allows).
    void line(std::string_view text);
    /// An integer right-aligned in `width` columns; throws if it needs more.
    void int_field(std::int64_t value, int width);
    /// A float as %12.5e (12 columns; negative values touch the previous field, as in EnSight).
    void float_field(float value);
    void end_line();
    /// Writes what is buffered.
    void flush();

  private:
    OutputFile& out_;
    std::string buffer_;
};

}  // namespace granary::ensight
