#pragma once
// Damage for the corruption tests: one byte of a file changed in place.

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>

namespace granary::testing {

/// Flips bit 5 of the byte at `offset` of `file` (calling it twice restores the file).
inline void flip_byte(const std::filesystem::path& file, std::uint64_t offset) {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    ASSERT_TRUE(f) << file;
    f.seekg(static_cast<std::streamoff>(offset));
    char c = 0;
    f.read(&c, 1);
    c = static_cast<char>(c ^ 0x20);
    f.seekp(static_cast<std::streamoff>(offset));
    f.write(&c, 1);
}

}  // namespace granary::testing
