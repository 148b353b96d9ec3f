#pragma once
// Parses EnSight case files, all of them (ensight-format.md §2): FORMAT, GEOMETRY, VARIABLE,
// TIME, FILE; comments, quotes, CR-LF, wrapped lists, wildcards.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "formats/ensight/ensight_data.h"

namespace granary::ensight {

/// A file named by the case file, with its optional time set and file set.
struct CaseFileRef {
    /// As written (quotes removed), relative to the case file's folder; '*' runs are wildcards.
    std::string pattern;
    std::optional<int> time_set;
    std::optional<int> file_set;
    /// Line of the case file that named it, for messages.
    std::size_t line = 0;
};

/// The `model:` line.
struct ModelEntry : CaseFileRef {
    bool change_coords_only = false;
    /// The 0-based step holding the connectivity when `change_coords_only cstep` is given.
    std::optional<int> connectivity_step;
    bool changing_geometry_per_part = false;
};

enum class VariableLocation { node, element, measured_node, case_constant };
enum class VariableShape {
    scalar,
    vector,
    tensor_symm,
    tensor_asym,
    complex_scalar,
    complex_vector
};

/// Components per value of `shape` (complex: of the real or the imaginary part).
int component_count(VariableShape shape);

/// One VARIABLE line.
struct VariableEntry {
    VariableLocation location = VariableLocation::node;
    VariableShape shape = VariableShape::scalar;
    std::string name;
    /// The (real part's) file; unused for constants.
    CaseFileRef file;
    /// Complex variables: the imaginary part's file and the frequency.
    std::optional<CaseFileRef> imaginary_file;
    double frequency = 0.0;
    /// `constant per case`: one value, or one per step of its time set.
    std::vector<double> constant_values;
};

/// One `time set:` block.
struct TimeSet {
    int number = 1;
    std::string description;
    std::vector<double> times;
    /// The number that replaces the wildcard for each step.
    std::vector<int> file_numbers;
};

/// One `file set:` block: how many steps each file of a single-file transient set holds.
struct FileSet {
    struct Entry {
        /// `filename index:` when the set's steps are spread over several files.
        std::optional<int> filename_index;
        int steps = 0;
    };
    int number = 1;
    std::vector<Entry> entries;
};

/// Everything a case file says.
struct CaseDefinition {
    std::filesystem::path path;
    Dialect dialect = Dialect::gold;
    ModelEntry model;
    std::optional<CaseFileRef> measured;
    std::vector<VariableEntry> variables;
    std::vector<TimeSet> time_sets;
    std::vector<FileSet> file_sets;
    /// Lines understood but not used (e.g. `match:`, `boundary:`, MATERIAL), for `info`.
    std::vector<std::string> notes;

    [[nodiscard]] const TimeSet* time_set(int number) const;
    [[nodiscard]] const FileSet* file_set(int number) const;
};

/// Parses the case file at `path`. Throws IoError if it cannot be read and FormatError naming
/// the file and line for anything it does not understand.
CaseDefinition parse_case_file(const std::filesystem::path& path);

/// Parses case-file text; `path` names it in messages and anchors relative file names.
CaseDefinition parse_case_text(std::string_view text, const std::filesystem::path& path);

/// The file `ref` names for step `index` of its time set (the wildcard run replaced by the
/// set's file number, zero-padded to the run's length), as a path beside the case file.
std::filesystem::path resolve_file(const CaseDefinition& c, const CaseFileRef& ref,
                                   std::size_t index);

}  // namespace granary::ensight
