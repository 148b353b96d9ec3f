#pragma once
// A deliberately simple reader of EnSight binary items, written from the byte layout in
// ensight-format.md (§3.2, §4.2, §5, §6), for tests that check what the writer produced
// independently of the writer's own code.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace granary::testing {

class ByteReader {
  public:
    ByteReader(const std::filesystem::path& path, bool big_endian, bool fortran);

    /// An 80-byte string with NUL and blank padding trimmed.
    std::string string80();
    std::int32_t int32();
    std::vector<std::int32_t> int32s(std::size_t n);
    std::vector<float> float32s(std::size_t n);
    [[nodiscard]] bool at_end() const { return pos_ == data_.size(); }
    [[nodiscard]] std::size_t size() const { return data_.size(); }

  private:
    void record_marker(std::size_t bytes);
    std::uint32_t raw32();

    std::vector<unsigned char> data_;
    std::size_t pos_ = 0;
    bool big_;
    bool fortran_;
};

/// The lines of a text file, without line ends.
std::vector<std::string> read_lines(const std::filesystem::path& path);

}  // namespace granary::testing
