#pragma once
// Pathlines as CSV for scripts: one row per particle per step, `id,step,time,x,y,z` and then
// the attributes (vectors as name_0, name_1, name_2). Written to a temporary name and committed
// when complete.

#include <filesystem>
#include <string>

#include "core/staged_file.h"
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
    StagedFile file_;
    std::vector<int> components_;
    std::string row_;
};

}  // namespace granary::filters
