#pragma once
// An EnSight run opened in two phases (style.md §5): open() parses the case file, checks that
// every file of every step exists and indexes single-file transient files (step → byte offset);
// load() reads one step, and only the parts of it that are asked for. Memory is bounded by one
// step, whatever the number of steps.

#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "formats/ensight/case_file.h"
#include "formats/ensight/geometry_reader.h"
#include "formats/ensight/step_source.h"
#include "formats/ensight/variable_reader.h"

namespace granary::ensight {

/// What load() reads.
struct StepSelection {
    bool geometry = true;
    bool particles = true;
    /// Variables to read by name; all of them when `all_variables` is true.
    std::vector<std::string> variables;
    bool all_variables = true;
};

/// One variable of one step.
struct VariableData {
    std::string name;
    VariableLocation location = VariableLocation::node;
    int components = 1;
    /// Measured variables: `components` values per particle, in the measured file's order.
    std::vector<float> particle_values;
    /// Node / element variables: one vector per geometry part.
    std::vector<std::vector<float>> part_values;
    /// Case constants: the value at this step.
    std::optional<double> constant;
};

/// One step as read.
struct StepData {
    std::size_t step = 0;
    double time = 0.0;
    std::optional<Geometry> geometry;
    std::optional<MeasuredParticles> particles;
    std::vector<VariableData> variables;

    /// The variable read under `name`, or null.
    [[nodiscard]] const VariableData* find_variable(std::string_view name) const;
    [[nodiscard]] VariableData* find_variable(std::string_view name);
};

/// An opened EnSight case.
class EnsightRun {
  public:
    /// Opens `case_file`: throws FormatError / IoError naming the file that is wrong.
    static EnsightRun open(const std::filesystem::path& case_file);

    [[nodiscard]] const CaseDefinition& definition() const { return case_; }
    /// The run's steps: the sorted union of the time values of every time set in use.
    [[nodiscard]] const std::vector<double>& times() const { return times_; }
    [[nodiscard]] std::size_t step_count() const { return times_.size(); }
    /// Encoding of the geometry (or, without a model, of the measured) files.
    [[nodiscard]] Encoding encoding() const { return encoding_; }
    [[nodiscard]] std::optional<ByteOrder> byte_order() const { return byte_order_; }

    /// Reads step `step`. Throws ValueError for a step out of range.
    [[nodiscard]] StepData load(std::size_t step, const StepSelection& selection = {}) const;
    /// The same into `out`, whose particle arrays (coordinates, IDs, measured variables) are
    /// read into again: a loop over steps of similar size then neither allocates nor clears
    /// them. What `out` held before is replaced either way.
    void load_into(std::size_t step, const StepSelection& selection, StepData& out) const;
    /// The number of particles at `step`, read from the measured file's header only.
    [[nodiscard]] std::size_t particle_count(std::size_t step) const;

    /// Where the data `ref` names for the run's step `step` lies (a variable file: encoding
    /// and byte order are the geometry's).
    [[nodiscard]] StepSource source(const CaseFileRef& ref, std::size_t step) const;
    /// The same for a geometry or measured file, whose encoding is read from its own start.
    [[nodiscard]] StepSource geometry_source(const CaseFileRef& ref, std::size_t step) const;

  private:
    EnsightRun() = default;
    std::size_t index_in_set(const CaseFileRef& ref, std::size_t step) const;
    /// Where step `index` of `ref`'s own time set lies.
    StepSource source_at(const CaseFileRef& ref, std::size_t index) const;
    /// Fills parts that came without elements from the change_coords_only connectivity step.
    void take_connectivity(Geometry& g) const;
    /// The particle count at `step` and, for binary files, the byte order it was read in.
    std::pair<std::size_t, std::optional<ByteOrder>> measured_header(std::size_t step) const;
    void index_file(const std::filesystem::path& path) const;

    CaseDefinition case_;
    std::vector<double> times_;
    Encoding encoding_ = Encoding::ascii;
    std::optional<ByteOrder> byte_order_;
    // Single-file transient files: where each BEGIN TIME STEP block starts (offset, line).
    mutable std::map<std::filesystem::path, std::vector<std::pair<std::size_t, std::size_t>>>
        blocks_;
};

}  // namespace granary::ensight
