#include "tests/formats/byte_reader.h"

#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace granary::testing {

ByteReader::ByteReader(const std::filesystem::path& path, bool big_endian, bool fortran)
    : big_(big_endian), fortran_(fortran) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw std::runtime_error("cannot open " + path.string());
    }
    data_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::uint32_t ByteReader::raw32() {
    if (pos_ + 4 > data_.size()) {
        throw std::runtime_error("read past the end at byte " + std::to_string(pos_));
    }
    const unsigned char* b = data_.data() + pos_;
    pos_ += 4;
    if (big_) {
        return (std::uint32_t{b[0]} << 24) | (std::uint32_t{b[1]} << 16) |
               (std::uint32_t{b[2]} << 8) | std::uint32_t{b[3]};
    }
    return (std::uint32_t{b[3]} << 24) | (std::uint32_t{b[2]} << 16) | (std::uint32_t{b[1]} << 8) |
           std::uint32_t{b[0]};
}

void ByteReader::record_marker(std::size_t bytes) {
    if (!fortran_) {
        return;
    }
    const auto at = pos_;
    const auto marker = raw32();
    if (marker != bytes) {
        throw std::runtime_error("Fortran record marker " + std::to_string(marker) + " at byte " +
                                 std::to_string(at) + ", expected " + std::to_string(bytes));
    }
}

std::string ByteReader::string80() {
    record_marker(80);
    if (pos_ + 80 > data_.size()) {
        throw std::runtime_error("string past the end at byte " + std::to_string(pos_));
    }
    std::string s(reinterpret_cast<const char*>(data_.data() + pos_), 80);
    pos_ += 80;
    record_marker(80);
    const auto end = s.find_last_not_of(std::string("\0 ", 2));
    return end == std::string::npos ? std::string() : s.substr(0, end + 1);
}

std::int32_t ByteReader::int32() {
    return int32s(1).front();
}

std::vector<std::int32_t> ByteReader::int32s(std::size_t n) {
    record_marker(4 * n);
    std::vector<std::int32_t> out(n);
    for (auto& v : out) {
        const auto u = raw32();
        std::memcpy(&v, &u, 4);
    }
    record_marker(4 * n);
    return out;
}

std::vector<float> ByteReader::float32s(std::size_t n) {
    record_marker(4 * n);
    std::vector<float> out(n);
    for (auto& v : out) {
        const auto u = raw32();
        std::memcpy(&v, &u, 4);
    }
    record_marker(4 * n);
    return out;
}

std::vector<std::string> read_lines(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) {
        throw std::runtime_error("cannot open " + path.string());
    }
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) {
        lines.push_back(line);
    }
    return lines;
}

}  // namespace granary::testing
