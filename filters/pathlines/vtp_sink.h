#pragma once
// Pathlines as VTK XML PolyData for ParaView: one polyline per line, point data `id` (uint64),
// `step` (uint32), `time` (float64) and the attributes. Streamed: memory does not grow with the
// number of lines.

#include <filesystem>
#include <optional>

#include "filters/pathlines/pathlines.h"
#include "formats/vtk_xml/polydata_writer.h"

namespace granary::filters {

class VtpPathlineSink final : public PathlineSink {
  public:
    explicit VtpPathlineSink(std::filesystem::path path);

    void begin(const std::vector<std::string>& attributes,
               const std::vector<int>& components) override;
    void line(const Pathline& line) override;
    void finish() override;

  private:
    std::filesystem::path path_;
    std::optional<vtk_xml::PolyDataStreamWriter> writer_;
    std::vector<std::uint64_t> ids_;
    std::vector<std::uint32_t> steps_;
};

}  // namespace granary::filters
