#include "filters/pathlines/csv_sink.h"

#include <fmt/compile.h>
#include <fmt/format.h>

#include <iterator>

namespace granary::filters {

CsvPathlineSink::CsvPathlineSink(const std::filesystem::path& path)
    : file_(path, "partial", std::size_t{1} << 20) {}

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
    file_.write(header);
}

void CsvPathlineSink::line(const Pathline& line) {
    for (std::size_t k = 0; k < line.steps.size(); ++k) {
        row_.clear();
        // Shortest round-trip formatting: the values read back exactly.
        fmt::format_to(std::back_inserter(row_), FMT_COMPILE("{},{},{},{},{},{}"), line.id,
                       line.steps[k], line.times[k], line.xyz[3 * k], line.xyz[3 * k + 1],
                       line.xyz[3 * k + 2]);
        for (std::size_t a = 0; a < line.values.size(); ++a) {
            const auto nc = static_cast<std::size_t>(components_[a]);
            for (std::size_t c = 0; c < nc; ++c) {
                fmt::format_to(std::back_inserter(row_), FMT_COMPILE(",{}"),
                               line.values[a][nc * k + c]);
            }
        }
        row_ += '\n';
        file_.write(row_);
    }
}

void CsvPathlineSink::finish() {
    file_.commit();
}

}  // namespace granary::filters
