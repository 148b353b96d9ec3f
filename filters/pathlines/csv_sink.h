#pragma once
// Pathlines as CSV for scripts: one row per particle per step, `id,step,time,x,y,z` and then
// the attributes (vectors as name_0, name_1, name_2). Written to a temporary name and renamed
// when complete.

#include <cstdio>
#include <filesystem>

#include "filters/pathlines/pathlines.h"

namespace granary::filters {

class CsvPathlineSink final : public PathlineSink {
  public:
    explicit CsvPathlineSink(std::filesystem::path path);
    ~CsvPathlineSink() override;
    CsvPathlineSink(const CsvPathlineSink&) = delete;
    CsvPathlineSink& operator=(const CsvPathlineSink&) = delete;

    void begin(const std::vector<std::string>& attributes,
               const std::vector<int>& components) override;
    void line(const Pathline& line) override;
    void finish() override;

  private:
    std::filesystem::path path_;
    std::filesystem::path temporary_;
    std::FILE* file_ = nullptr;
    std::vector<int> components_;
    std::string row_;
};

}  // namespace granary::filters
