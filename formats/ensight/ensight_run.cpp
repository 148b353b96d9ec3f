#include "formats/ensight/ensight_run.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <set>
#include <utility>

#include "core/error.h"
#include "formats/ensight/ascii_input.h"
#include "formats/ensight/binary_input.h"

namespace fs = std::filesystem;

namespace granary::ensight {

VariableData* StepData::find_variable(std::string_view name) {
    return const_cast<VariableData*>(std::as_const(*this).find_variable(name));
}

const VariableData* StepData::find_variable(std::string_view name) const {
    for (const auto& v : variables) {
        if (v.name == name) {
            return &v;
        }
    }
    return nullptr;
}

namespace {

constexpr std::string_view kBeginStep = "BEGIN TIME STEP";

bool has_wildcard(const CaseFileRef& ref) {
    return ref.pattern.find('*') != std::string::npos;
}

// A file that holds several steps between BEGIN/END TIME STEP markers.
bool single_file_transient(const CaseDefinition& c, const CaseFileRef& ref) {
    if (ref.file_set) {
        return true;
    }
    const TimeSet* ts = ref.time_set ? c.time_set(*ref.time_set) : nullptr;
    return ts != nullptr && ts->times.size() > 1 && !has_wildcard(ref);
}

// Every file reference of the case, each with what it is for messages.
std::vector<std::pair<const CaseFileRef*, std::string>> file_refs(const CaseDefinition& c) {
    std::vector<std::pair<const CaseFileRef*, std::string>> refs;
    if (!c.model.pattern.empty()) {
        refs.emplace_back(&c.model, "the model geometry");
    }
    if (c.measured) {
        refs.emplace_back(&*c.measured, "the measured geometry");
    }
    for (const auto& v : c.variables) {
        if (v.location == VariableLocation::case_constant) {
            continue;
        }
        refs.emplace_back(&v.file, fmt::format("variable '{}'", v.name));
        if (v.imaginary_file) {
            refs.emplace_back(&*v.imaginary_file, fmt::format("variable '{}' (imaginary)", v.name));
        }
    }
    return refs;
}

std::size_t steps_in_set(const CaseDefinition& c, const CaseFileRef& ref) {
    const TimeSet* ts = ref.time_set ? c.time_set(*ref.time_set) : nullptr;
    return ts == nullptr ? 1 : ts->times.size();
}

}  // namespace

EnsightRun EnsightRun::open(const fs::path& case_file) {
    EnsightRun run;
    run.case_ = parse_case_file(case_file);
    const auto& c = run.case_;
    if (c.model.pattern.empty() && !c.measured) {
        throw FormatError(case_file.string(), std::nullopt, std::nullopt,
                          "the case names neither a model nor a measured geometry file");
    }

    // The run's steps: every time value of every time set that some file or constant uses.
    std::set<double> times;
    auto add_set = [&](std::optional<int> number) {
        if (const TimeSet* ts = number ? c.time_set(*number) : nullptr) {
            times.insert(ts->times.begin(), ts->times.end());
        }
    };
    for (const auto& [ref, what] : file_refs(c)) {
        add_set(ref->time_set);
    }
    for (const auto& v : c.variables) {
        if (v.location == VariableLocation::case_constant) {
            add_set(v.file.time_set);
        }
    }
    run.times_.assign(times.begin(), times.end());
    if (run.times_.empty()) {
        run.times_.push_back(c.time_sets.empty() || c.time_sets.front().times.empty()
                                 ? 0.0
                                 : c.time_sets.front().times.front());
    }

    // A missing file of a wildcard series is an error now, not at step 347.
    for (const auto& [ref, what] : file_refs(c)) {
        const std::size_t n = single_file_transient(c, *ref) ? 1 : steps_in_set(c, *ref);
        for (std::size_t i = 0; i < n; ++i) {
            const auto path = resolve_file(c, *ref, i);
            if (!fs::is_regular_file(path)) {
                throw IoError(fmt::format("{}: {} for step {} is missing: '{}' (named on line {})",
                                          case_file.string(), what, i, path.string(), ref->line));
            }
        }
    }

    // Encoding from the geometry file (variable files carry no marker of their own).
    const CaseFileRef& main = c.model.pattern.empty() ? *c.measured : c.model;
    const auto first = FileBytes::open(resolve_file(c, main, 0));
    const auto sniffed = sniff_encoding(*first);
    run.encoding_ = sniffed.encoding;
    run.byte_order_ = sniffed.byte_order;
    if (run.encoding_ == Encoding::c_binary) {
        // C binary says nothing of its byte order: learn it from the first count read.
        run.byte_order_ =
            c.measured ? read_measured_geometry(run.geometry_source(*c.measured, 0)).byte_order
                       : read_geometry(run.geometry_source(c.model, 0), c.dialect).byte_order;
    }
    return run;
}

std::size_t EnsightRun::index_in_set(const CaseFileRef& ref, std::size_t step) const {
    const TimeSet* ts = ref.time_set ? case_.time_set(*ref.time_set) : nullptr;
    if (ts == nullptr || ts->times.empty()) {
        return 0;
    }
    const double t = times_[step];
    const auto it = std::upper_bound(ts->times.begin(), ts->times.end(), t);
    return it == ts->times.begin() ? 0 : static_cast<std::size_t>(it - ts->times.begin()) - 1;
}

void EnsightRun::index_file(const fs::path& path) const {
    if (blocks_.contains(path)) {
        return;
    }
    const auto file = FileBytes::open(path);
    const auto text = file->view();
    const bool fortran = sniff_encoding(*file).encoding == Encoding::fortran_binary;
    std::vector<std::pair<std::size_t, std::size_t>> blocks;
    std::size_t line = 1;
    std::size_t counted = 0;
    for (auto at = text.find(kBeginStep); at != std::string_view::npos;
         at = text.find(kBeginStep, at + kBeginStep.size())) {
        line += static_cast<std::size_t>(
            std::count(text.begin() + static_cast<std::ptrdiff_t>(counted),
                       text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
        counted = at;
        blocks.emplace_back(fortran && at >= 4 ? at - 4 : at, line);
    }
    blocks_.emplace(path, std::move(blocks));
}

StepSource EnsightRun::source(const CaseFileRef& ref, std::size_t step) const {
    if (step >= times_.size()) {
        throw ValueError(fmt::format("step {} is out of range: {} has {} steps", step,
                                     case_.path.string(), times_.size()));
    }
    return source_at(ref, index_in_set(ref, step));
}

StepSource EnsightRun::source_at(const CaseFileRef& ref, std::size_t index) const {
    StepSource s;
    s.encoding = encoding_;
    s.byte_order = byte_order_;
    if (!single_file_transient(case_, ref)) {
        s.file = FileBytes::open(resolve_file(case_, ref, index));
        return s;
    }
    const auto path = resolve_file(case_, ref, 0);
    index_file(path);
    const auto& blocks = blocks_.at(path);
    if (index >= blocks.size()) {
        throw FormatError(path.string(), std::nullopt, std::nullopt,
                          fmt::format("holds {} BEGIN TIME STEP blocks, but step {} of its time "
                                      "set is needed",
                                      blocks.size(), index));
    }
    s.file = FileBytes::open(path);
    s.offset = blocks[index].first;
    s.first_line = blocks[index].second;
    return s;
}

StepData EnsightRun::load(std::size_t step, const StepSelection& selection) const {
    StepData d;
    load_into(step, selection, d);
    return d;
}

void EnsightRun::load_into(std::size_t step, const StepSelection& selection, StepData& d) const {
    if (step >= times_.size()) {
        throw ValueError(fmt::format("step {} is out of range: {} has {} steps", step,
                                     case_.path.string(), times_.size()));
    }
    return with_context(
        fmt::format("reading step {} (t = {}) of {}", step, times_[step], case_.path.string()),
        [&] {
            // The particle arrays of the step `d` held are read into again (a viewer or a
            // converter reads step after step of the same size); everything else is replaced.
            std::vector<VariableData> previous = std::move(d.variables);
            d.variables.clear();
            d.geometry.reset();
            d.step = step;
            d.time = times_[step];
            auto recycled = [&previous](const std::string& name) {
                for (auto& v : previous) {
                    if (v.name == name) {
                        return std::move(v.particle_values);
                    }
                }
                return std::vector<float>{};
            };
            auto wanted = [&](const VariableEntry& v) {
                return selection.all_variables ||
                       std::find(selection.variables.begin(), selection.variables.end(), v.name) !=
                           selection.variables.end();
            };
            bool need_parts = selection.geometry;
            bool need_particles = selection.particles;
            for (const auto& v : case_.variables) {
                if (wanted(v)) {
                    need_parts = need_parts || v.location == VariableLocation::node ||
                                 v.location == VariableLocation::element;
                    need_particles =
                        need_particles || v.location == VariableLocation::measured_node;
                }
            }
            auto order = byte_order_;
            if (need_parts && !case_.model.pattern.empty()) {
                d.geometry = read_geometry(geometry_source(case_.model, step), case_.dialect);
                if (case_.model.change_coords_only) {
                    take_connectivity(*d.geometry);
                }
                order = d.geometry->byte_order ? d.geometry->byte_order : order;
            }
            if (need_particles && case_.measured) {
                MeasuredGeometry m;
                if (d.particles) {
                    m.particles = std::move(*d.particles);
                }
                read_measured_geometry(geometry_source(*case_.measured, step), m);
                order = m.byte_order ? m.byte_order : order;
                d.particles = std::move(m.particles);
            } else {
                d.particles.reset();
            }
            for (const auto& v : case_.variables) {
                if (!wanted(v)) {
                    continue;
                }
                VariableData out;
                out.name = v.name;
                out.location = v.location;
                out.components = component_count(v.shape);
                if (v.location == VariableLocation::case_constant) {
                    if (!v.constant_values.empty()) {
                        const auto i =
                            std::min(index_in_set(v.file, step), v.constant_values.size() - 1);
                        out.constant = v.constant_values[i];
                    }
                    d.variables.push_back(std::move(out));
                    continue;
                }
                auto read = [&](const CaseFileRef& ref, const std::string& name) {
                    VariableData r = out;
                    r.name = name;
                    auto src = source(ref, step);
                    src.byte_order = order;
                    if (v.location == VariableLocation::measured_node) {
                        if (!d.particles) {
                            throw FormatError(
                                case_.path.string(), ref.line, std::nullopt,
                                fmt::format("variable '{}' is per measured node but the "
                                            "case has no measured geometry",
                                            v.name));
                        }
                        r.particle_values = recycled(name);
                        read_measured_variable(src, d.particles->count(), r.components,
                                               r.particle_values);
                    } else if (!d.geometry) {
                        throw FormatError(
                            case_.path.string(), ref.line, std::nullopt,
                            fmt::format("variable '{}' needs the model geometry, which "
                                        "the case does not name",
                                        v.name));
                    } else if (v.location == VariableLocation::node) {
                        r.part_values =
                            read_node_variable(src, case_.dialect, d.geometry->parts, r.components);
                    } else {
                        r.part_values = read_element_variable(src, case_.dialect, d.geometry->parts,
                                                              r.components);
                    }
                    return r;
                };
                if (v.imaginary_file) {
                    d.variables.push_back(read(v.file, v.name + "_r"));
                    d.variables.push_back(read(*v.imaginary_file, v.name + "_i"));
                } else {
                    d.variables.push_back(read(v.file, v.name));
                }
            }
            if (!selection.geometry) {
                d.geometry.reset();
            }
            if (!selection.particles) {
                d.particles.reset();
            }
        });
}

StepSource EnsightRun::geometry_source(const CaseFileRef& ref, std::size_t step) const {
    // Geometry and measured files announce their own encoding at the start of the file.
    auto s = source(ref, step);
    const auto sniffed = sniff_encoding(*s.file);
    s.encoding = sniffed.encoding;
    if (sniffed.byte_order) {
        s.byte_order = sniffed.byte_order;
    }
    return s;
}

void EnsightRun::take_connectivity(Geometry& g) const {
    // With change_coords_only, a step's file may hold coordinates only; its elements are those
    // of the connectivity step (cstep, 0 when not given).
    const bool missing =
        std::any_of(g.parts.begin(), g.parts.end(), [](const Part& p) { return p.blocks.empty(); });
    if (!missing) {
        return;
    }
    const auto index = static_cast<std::size_t>(case_.model.connectivity_step.value_or(0));
    auto src = source_at(case_.model, index);
    const auto sniffed = sniff_encoding(*src.file);
    src.encoding = sniffed.encoding;
    if (sniffed.byte_order) {
        src.byte_order = sniffed.byte_order;
    }
    const auto full = read_geometry(src, case_.dialect);
    for (auto& p : g.parts) {
        if (!p.blocks.empty()) {
            continue;
        }
        const auto it = std::find_if(full.parts.begin(), full.parts.end(),
                                     [&](const Part& f) { return f.number == p.number; });
        if (it == full.parts.end() || it->node_count() != p.node_count()) {
            throw FormatError(src.file->path().string(), std::nullopt, std::nullopt,
                              fmt::format("change_coords_only: part {} has {} nodes here but {} "
                                          "in the connectivity step {}",
                                          p.number, p.node_count(),
                                          it == full.parts.end() ? 0 : it->node_count(), index));
        }
        p.blocks = it->blocks;
    }
}

std::size_t EnsightRun::particle_count(std::size_t step) const {
    return case_.measured ? measured_header(step).first : 0;
}

std::pair<std::size_t, std::optional<ByteOrder>> EnsightRun::measured_header(
    std::size_t step) const {
    const auto src = source(*case_.measured, step);
    const auto sniffed = sniff_encoding(*src.file);
    if (sniffed.encoding == Encoding::ascii) {
        AsciiInput in(src.file, src.offset, src.first_line);
        auto first = in.line("a description or BEGIN TIME STEP");
        if (first.find(kBeginStep) != std::string_view::npos) {
            in.line("the description");
        }
        in.line("'particle coordinates'");
        return {in.count_line(src.file->size(), "the particle count"), std::nullopt};
    }
    BinaryInput in(
        src.file,
        sniffed.encoding == Encoding::fortran_binary ? Framing::fortran : Framing::c_binary,
        sniffed.byte_order ? sniffed.byte_order : byte_order_, src.offset);
    if (in.offset() == 0) {
        in.string80("the binary banner");
    }
    if (in.peek_string80().value_or("").find(kBeginStep) != std::string::npos) {
        in.string80("BEGIN TIME STEP");
    }
    in.string80("the description");
    in.string80("'particle coordinates'");
    const auto n = in.count(16, "the particle count");
    return {n, in.byte_order()};
}

}  // namespace granary::ensight
