#pragma once
// Pathlines as VTK XML PolyData for ParaView: one polyline per line, point data `id` (uint64),
// `step` (uint32), `time` (float64) and the attributes. The extractor tells it the number of
// samples first, so every array is written straight to its place in the file as lines arrive
// (see PolyDataStreamWriter): memory does not grow with the number of lines.

#include <filesystem>
#include <optional>

#include "filters/pathlines/pathlines.h"
#include "formats/vtk_xml/polydata_writer.h"

namespace granary::filters {

class VtpPathlineSink final : public PathlineSink {
  public:
    explicit VtpPathlineSink(std::filesystem::path path);

    [[nodiscard]] bool needs_sample_count() const override { return true; }
    void expect_samples(std::uint64_t samples) override { samples_ = samples; }
    void begin(const std::vector<std::string>& attributes,
               const std::vector<int>& components) override;
    void line(const Pathline& line) override;
    void finish() override;

  private:
    std::filesystem::path path_;
    std::optional<std::uint64_t> samples_;
    std::optional<vtk_xml::PolyDataStreamWriter> writer_;
    std::vector<std::uint64_t> ids_;
    std::vector<std::uint32_t> steps_;
};

}  // namespace granary::filters
