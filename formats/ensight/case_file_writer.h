#pragma once
// Writes the EnSight case file (ensight-format.md §2): FORMAT, GEOMETRY, VARIABLE and TIME.

#include <filesystem>
#include <string>
#include <vector>

#include "formats/ensight/ensight_data.h"

namespace granary::ensight {

/// One VARIABLE line.
struct CaseVariable {
    /// The keyword, e.g. "scalar per measured node" or "vector per node".
    std::string kind;
    /// The description (one token, so every reader takes it as the name).
    std::string name;
    /// File name relative to the case file; a run of '*' stands for the step number.
    std::string file;
    bool transient = true;
};

/// Everything a case file says. All transient files use time set 1.
struct CaseFile {
    Dialect dialect = Dialect::gold;
    std::string model_file;
    bool model_transient = false;
    /// Empty when the case has no measured (particle) data.
    std::string measured_file;
    bool measured_transient = true;
    std::vector<CaseVariable> variables;
    std::vector<double> times;
    int start_number = 0;
    int increment = 1;
};

/// Writes `c` to `path`; throws ValueError for names with blanks or no steps.
void write_case_file(const std::filesystem::path& path, const CaseFile& c);

/// `pattern` with its run of '*' replaced by `number`, zero-padded to the run's length.
std::string step_file_name(const std::string& pattern, int number);

}  // namespace granary::ensight
