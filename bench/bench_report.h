#pragma once
// Small helpers shared by the benchmarks' reports: numbers with thousands separators and the
// bytes a folder holds.

#include <cstdint>
#include <filesystem>
#include <string>

namespace granary::bench {

/// 1234567 as "1,234,567".
inline std::string with_commas(std::uint64_t v) {
    const std::string digits = std::to_string(v);
    std::string s;
    for (std::size_t i = 0; i < digits.size(); ++i) {
        if (i > 0 && (digits.size() - i) % 3 == 0) {
            s += ',';
        }
        s += digits[i];
    }
    return s;
}

/// Bytes of every regular file below `dir`.
inline std::uint64_t folder_bytes(const std::filesystem::path& dir) {
    std::uint64_t total = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
        if (e.is_regular_file()) {
            total += e.file_size();
        }
    }
    return total;
}

}  // namespace granary::bench
