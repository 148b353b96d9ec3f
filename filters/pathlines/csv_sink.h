#pragma once
// Pathlines as CSV for scripts: one row per particle per step, `id,step,time,x,y,z` and then
// the attributes (vectors as name_0, name_1, name_2), every number in its shortest form that
// reads back exactly. Rows are formatted in parallel in batches (CsvRowBatch), written in order
// to a temporary name and committed when complete.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/staged_file.h"
#include "filters/pathlines/csv_rows.h"
#include "filters/pathlines/pathlines.h"

namespace granary::filters {

class CsvPathlineSink final : public PathlineSink {
  public:
    explicit CsvPathlineSink(const std::filesystem::path& path);

    void begin(const std::vector<std::string>& attributes,
               const std::vector<int>& components) override;
    void line(const Pathline& line) override;
    void finish() override;

  private:
    void write_batch();

    StagedFile file_;
    std::optional<CsvRowBatch> batch_;
    std::vector<std::string> pieces_;
};

}  // namespace granary::filters
