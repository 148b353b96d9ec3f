#include "filters/pathlines/vtp_sink.h"

#include <fmt/format.h>

#include "core/error.h"

namespace granary::filters {

VtpPathlineSink::VtpPathlineSink(std::filesystem::path path) : path_(std::move(path)) {}

void VtpPathlineSink::begin(const std::vector<std::string>& attributes,
                            const std::vector<int>& components) {
    if (!samples_) {
        throw ValueError(fmt::format(
            "'{}': a VTP sink lays out its arrays by the number of samples, which it was not told",
            path_.string()));
    }
    std::vector<vtk_xml::ArraySpec> specs = {{"id", vtk_xml::ValueType::uint64, 1},
                                             {"step", vtk_xml::ValueType::uint32, 1},
                                             {"time", vtk_xml::ValueType::float64, 1}};
    for (std::size_t a = 0; a < attributes.size(); ++a) {
        specs.push_back({attributes[a], vtk_xml::ValueType::float32, components[a]});
    }
    writer_.emplace(path_, vtk_xml::Cells::lines, vtk_xml::ValueType::float32, std::move(specs),
                    *samples_);
}

void VtpPathlineSink::line(const Pathline& line) {
    const auto n = line.steps.size();
    ids_.assign(n, line.id);
    steps_.assign(line.steps.begin(), line.steps.end());
    writer_->append_points(line.xyz);
    writer_->append_point_data(0, ids_);
    writer_->append_point_data(1, steps_);
    writer_->append_point_data(2, line.times);
    for (std::size_t a = 0; a < line.values.size(); ++a) {
        writer_->append_point_data(3 + a, line.values[a]);
    }
    writer_->append_line(n);
}

void VtpPathlineSink::finish() {
    writer_->finish();
}

}  // namespace granary::filters
