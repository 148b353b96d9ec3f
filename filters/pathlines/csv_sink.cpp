#include "filters/pathlines/csv_sink.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.h"

namespace granary::filters {

CsvPathlineSink::CsvPathlineSink(std::filesystem::path path)
    : path_(std::move(path)),
      temporary_(path_.parent_path() /
                 fmt::format(".{}.tmp-{}", path_.filename().string(), ::getpid())) {
    file_ = std::fopen(temporary_.c_str(), "wb");
    if (file_ == nullptr) {
        throw IoError(
            fmt::format("cannot create '{}': {}", temporary_.string(), std::strerror(errno)));
    }
}

CsvPathlineSink::~CsvPathlineSink() {
    if (file_ != nullptr) {
        std::fclose(file_);
        std::error_code ignored;
        std::filesystem::remove(temporary_, ignored);
    }
}

void CsvPathlineSink::begin(const std::vector<std::string>& attributes,
                            const std::vector<int>& components) {
    components_ = components;
    std::string header = "id,step,time,x,y,z";
    for (std::size_t a = 0; a < attributes.size(); ++a) {
        if (components[a] == 1) {
            header += "," + attributes[a];
            continue;
        }
        for (int c = 0; c < components[a]; ++c) {
            header += fmt::format(",{}_{}", attributes[a], c);
        }
    }
    header += "\n";
    std::fwrite(header.data(), 1, header.size(), file_);
}

void CsvPathlineSink::line(const Pathline& line) {
    for (std::size_t k = 0; k < line.steps.size(); ++k) {
        row_.clear();
        // Shortest round-trip formatting: the values read back exactly.
        fmt::format_to(std::back_inserter(row_), "{},{},{},{},{},{}", line.id, line.steps[k],
                       line.times[k], line.xyz[3 * k], line.xyz[3 * k + 1], line.xyz[3 * k + 2]);
        for (std::size_t a = 0; a < line.values.size(); ++a) {
            const auto nc = static_cast<std::size_t>(components_[a]);
            for (std::size_t c = 0; c < nc; ++c) {
                fmt::format_to(std::back_inserter(row_), ",{}", line.values[a][nc * k + c]);
            }
        }
        row_ += '\n';
        if (std::fwrite(row_.data(), 1, row_.size(), file_) != row_.size()) {
            throw IoError(
                fmt::format("cannot write '{}': {}", temporary_.string(), std::strerror(errno)));
        }
    }
}

void CsvPathlineSink::finish() {
    const bool ok = std::fflush(file_) == 0 && ::fsync(::fileno(file_)) == 0;
    std::fclose(file_);
    file_ = nullptr;
    if (!ok) {
        std::filesystem::remove(temporary_);
        throw IoError(fmt::format("cannot write '{}'", temporary_.string()));
    }
    std::filesystem::rename(temporary_, path_);
}

}  // namespace granary::filters
