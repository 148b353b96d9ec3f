#pragma once
// Small helpers shared by the benchmarks' reports: numbers with thousands separators, the
// bytes a folder holds, the machine's load.

#include <cstdint>
#include <cstdio>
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

/// The 1-minute load average (-1 when unknown): other processes on the machine disturb timings.
inline double load_average() {
    std::FILE* f = std::fopen("/proc/loadavg", "r");
    double load = -1.0;
    if (f != nullptr) {
        if (std::fscanf(f, "%lf", &load) != 1) {
            load = -1.0;
        }
        std::fclose(f);
    }
    return load;
}

}  // namespace granary::bench
