#include "converters/ensight_to_store.h"

#include <fmt/format.h>
#include <tbb/parallel_pipeline.h>

#include <chrono>
#include <cmath>
#include <optional>

#include "core/error.h"
#include "core/log.h"
#include "core/progress.h"
#include "formats/ensight/ensight_run.h"
#include "formats/store/store_reader.h"

namespace granary::convert {
namespace {

using ensight::EnsightRun;
using ensight::VariableLocation;

std::string dialect_name(ensight::Dialect d) {
    return d == ensight::Dialect::gold ? "ensight gold" : "ensight 6";
}

std::string encoding_name(ensight::Encoding e) {
    switch (e) {
        case ensight::Encoding::ascii:
            return "ascii";
        case ensight::Encoding::c_binary:
            return "c binary";
        case ensight::Encoding::fortran_binary:
            return "fortran binary";
    }
    return "unknown";
}

// The per-particle and per-part variables a step will hold, in the order of the case file
// (complex variables as their real and imaginary parts).
struct VariableLayout {
    std::vector<store::AttributeInfo> attributes;  // [0] position
    std::vector<store::PartVariableInfo> part_variables;
};

VariableLayout layout_of(const EnsightRun& run, const ConvertOptions& o) {
    VariableLayout l;
    l.attributes.push_back(
        {"position", store::ValueType::float32, 3, o.store.position_codec, {}, {}});
    for (const auto& v : run.definition().variables) {
        const int nc = ensight::component_count(v.shape);
        std::vector<std::string> names = {v.name};
        if (v.imaginary_file) {
            names = {v.name + "_r", v.name + "_i"};
        }
        for (const auto& n : names) {
            if (v.location == VariableLocation::measured_node) {
                if (o.ids == IdSource::variable && n == o.id_variable) {
                    continue;  // it becomes the IDs
                }
                l.attributes.push_back(
                    {n, store::ValueType::float32, nc, o.store.column_codec, {}, {}});
            } else if (v.location == VariableLocation::node ||
                       v.location == VariableLocation::element) {
                l.part_variables.push_back({n, nc, v.location == VariableLocation::element});
            }
        }
    }
    return l;
}

const ensight::VariableData* find_variable(const ensight::StepData& d, const std::string& name) {
    for (const auto& v : d.variables) {
        if (v.name == name) {
            return &v;
        }
    }
    return nullptr;
}

// Reads the run's steps in order and turns each into what the store holds, resolving IDs.
class StepSource {
  public:
    StepSource(const EnsightRun& run, const VariableLayout& layout, const ConvertOptions& o)
        : run_(run), layout_(layout), options_(o), tracker_(o.tracker) {}

    store::StepContent next(std::size_t step, bool& topology_changed) {
        run_.load_into(step, {}, data_);
        store::StepContent c;
        auto& p = c.particles;
        p.time = data_.time;
        const std::size_t n = data_.particles ? data_.particles->count() : 0;
        if (data_.particles) {
            p.position = data_.particles->xyz;
        }
        for (std::size_t a = 1; a < layout_.attributes.size(); ++a) {
            const auto* v = find_variable(data_, layout_.attributes[a].name);
            p.attributes.push_back(v ? v->particle_values : std::vector<float>{});
        }
        resolve_ids(step, p, n);
        if (data_.geometry) {
            for (std::size_t k = 0; k < data_.geometry->parts.size(); ++k) {
                c.parts.push_back(part(k));
            }
        }
        topology_changed = !c.parts.empty() && !same_topology(c.parts);
        if (topology_changed) {
            previous_.clear();
            for (const auto& part : c.parts) {
                previous_.push_back({part.number, part.name, part.xyz.size(), part.elements});
            }
        }
        return c;
    }

    const tracking::TrackingStats& tracking() const { return tracker_.stats(); }

    /// --append with --ids order: every step must have the count the store's steps have.
    void expect_count(std::size_t n) { first_count_ = n; }

    /// --append with --ids track: the tracker continues from the store's last step.
    void resume_tracking(const store::Store& s) {
        const auto& m = s.manifest();
        const auto last = s.read_step(m.steps.size() - 1);
        tracking::StepParticles sp;
        sp.xyz = last.position;
        const auto names = s.attribute_names({});
        for (std::size_t a = 0; a < names.size(); ++a) {
            const auto nc = m.attribute(names[a])->components;
            if (names[a] == "velocity" && nc == 3) {
                sp.velocity = last.attributes[a];
            } else if (names[a] == "radius" && nc == 1) {
                sp.radius = last.attributes[a];
            }
        }
        tracker_.resume(sp, last.ids, m.ids.max + 1);
    }

  private:
    void resolve_ids(std::size_t step, store::ParticleStep& p, std::size_t n) {
        p.ids.resize(n);
        switch (options_.ids) {
            case IdSource::file:
                for (std::size_t i = 0; i < n; ++i) {
                    const auto id = data_.particles->ids[i];
                    if (id < 0) {
                        throw ValueError(fmt::format(
                            "step {}: particle {} has ID {}; IDs must not be negative (use "
                            "--ids order or --ids track)",
                            step, i + 1, id));
                    }
                    p.ids[i] = static_cast<std::uint64_t>(id);
                }
                return;
            case IdSource::variable: {
                const auto* v = find_variable(data_, options_.id_variable);
                if (v == nullptr || v->location != VariableLocation::measured_node ||
                    v->components != 1 || v->particle_values.size() != n) {
                    throw ValueError(fmt::format(
                        "step {}: --id-variable '{}' is not a scalar per measured node here", step,
                        options_.id_variable));
                }
                for (std::size_t i = 0; i < n; ++i) {
                    const float f = v->particle_values[i];
                    if (!(f >= 0.0f) || f > 16777216.0f || std::floor(f) != f) {
                        throw ValueError(fmt::format(
                            "step {}: particle {} has '{}' = {}, which is not an ID (a whole "
                            "number from 0 to 2^24 that a float holds exactly)",
                            step, i + 1, options_.id_variable, f));
                    }
                    p.ids[i] = static_cast<std::uint64_t>(f);
                }
                return;
            }
            case IdSource::order:
                if (first_count_ && n != *first_count_) {
                    throw ValueError(fmt::format(
                        "--ids order needs the same particle count at every step: the first has "
                        "{}, step {} has {} (use --ids track)",
                        *first_count_, step, n));
                }
                first_count_ = n;
                for (std::size_t i = 0; i < n; ++i) {
                    p.ids[i] = i + 1;
                }
                return;
            case IdSource::track: {
                tracking::StepParticles sp;
                sp.xyz = p.position;
                if (const auto* v = find_variable(data_, "velocity");
                    v && v->components == 3 && v->particle_values.size() == 3 * n) {
                    sp.velocity = v->particle_values;
                }
                if (const auto* r = find_variable(data_, "radius");
                    r && r->components == 1 && r->particle_values.size() == n) {
                    sp.radius = r->particle_values;
                }
                const double dt = step > 0 ? run_.times()[step] - run_.times()[step - 1] : 0.0;
                p.ids = tracker_.next(sp, dt);
                return;
            }
        }
    }

    store::PartStep part(std::size_t k) const {
        const auto& g = data_.geometry->parts[k];
        store::PartStep s;
        s.number = g.number;
        s.name = g.name;
        s.xyz.resize(3 * g.node_count());
        for (std::size_t i = 0; i < g.node_count(); ++i) {
            s.xyz[3 * i] = g.x[i];
            s.xyz[3 * i + 1] = g.y[i];
            s.xyz[3 * i + 2] = g.z[i];
        }
        for (const auto& b : g.blocks) {
            s.elements.push_back({std::string(ensight::keyword(b.type)), b.element_count(),
                                  b.connectivity, b.counts, b.face_counts});
        }
        for (const auto& v : layout_.part_variables) {
            const auto* d = find_variable(data_, v.name);
            s.values.push_back(d && k < d->part_values.size() ? d->part_values[k]
                                                              : std::vector<float>{});
        }
        return s;
    }

    bool same_topology(const std::vector<store::PartStep>& parts) const {
        if (parts.size() != previous_.size()) {
            return false;
        }
        for (std::size_t k = 0; k < parts.size(); ++k) {
            const auto& a = parts[k];
            const auto& b = previous_[k];
            if (a.number != b.number || a.name != b.name || a.xyz.size() != b.coordinates ||
                a.elements != b.elements) {
                return false;
            }
        }
        return true;
    }

    struct Topology {
        int number;
        std::string name;
        std::size_t coordinates;
        std::vector<store::PartElements> elements;
    };

    const EnsightRun& run_;
    const VariableLayout& layout_;
    const ConvertOptions& options_;
    tracking::ParticleTracker tracker_;
    ensight::StepData data_;
    std::vector<Topology> previous_;
    std::optional<std::size_t> first_count_;
};

struct Batch {
    std::size_t number = 0;
    std::vector<store::StepContent> steps;
    std::vector<bool> topology_here;
    std::optional<store::BuiltChunk> built;
};

std::string id_source_name(IdSource s) {
    switch (s) {
        case IdSource::file:
            return "file";
        case IdSource::variable:
            return "variable";
        case IdSource::order:
            return "order";
        case IdSource::track:
            return "track";
    }
    return "file";
}

}  // namespace

ConvertSummary convert_ensight(const std::filesystem::path& case_file,
                               const std::filesystem::path& store_path,
                               const ConvertOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    if (options.ids == IdSource::variable && options.id_variable.empty()) {
        throw ValueError("--ids variable needs --id-variable NAME");
    }
    const auto run = EnsightRun::open(case_file);
    if (!run.definition().measured) {
        throw ValueError(
            fmt::format("'{}' has no measured (particle) data to convert", case_file.string()));
    }
    const auto layout = layout_of(run, options);
    if (options.ids == IdSource::variable) {
        bool found = false;
        for (const auto& v : run.definition().variables) {
            found = found || (v.name == options.id_variable &&
                              v.location == VariableLocation::measured_node);
        }
        if (!found) {
            throw ValueError(
                fmt::format("--id-variable '{}': '{}' has no such per-particle "
                            "variable",
                            options.id_variable, case_file.string()));
        }
    }

    std::optional<store::StoreWriter> writer;
    std::size_t first_step = 0;
    if (options.append) {
        writer.emplace(store::StoreWriter::append(store_path, options.when_locked));
        const auto& m = writer->manifest();
        if (m.ids.source != id_source_name(options.ids)) {
            throw ValueError(fmt::format("the store's IDs come from '{}', not '{}'", m.ids.source,
                                         id_source_name(options.ids)));
        }
        if (m.attributes.size() != layout.attributes.size()) {
            throw ValueError("the run's particle variables differ from the store's");
        }
        for (std::size_t a = 0; a < layout.attributes.size(); ++a) {
            if (m.attributes[a].name != layout.attributes[a].name ||
                m.attributes[a].components != layout.attributes[a].components) {
                throw ValueError(
                    fmt::format("the run's variable '{}' does not match the "
                                "store's '{}'",
                                layout.attributes[a].name, m.attributes[a].name));
            }
        }
        first_step = writer->next_step();
        if (first_step > run.step_count()) {
            throw ValueError(fmt::format("the store has {} steps, the run only {}", first_step,
                                         run.step_count()));
        }
        for (std::size_t s = 0; s < first_step; ++s) {
            if (std::abs(m.steps[s].time - run.times()[s]) >
                1e-9 * std::max(1.0, std::abs(run.times()[s]))) {
                throw ValueError(fmt::format(
                    "step {}: the store's time {} is not the run's {}: not the same run", s,
                    m.steps[s].time, run.times()[s]));
            }
        }
    } else {
        store::Manifest header;
        header.generator = fmt::format("granary {}", GRANARY_VERSION);
        header.source = {std::filesystem::absolute(case_file).string(),
                         dialect_name(run.definition().dialect), encoding_name(run.encoding())};
        header.ids.source = id_source_name(options.ids);
        header.ids.variable = options.id_variable;
        header.attributes = layout.attributes;
        header.part_variables = layout.part_variables;
        writer.emplace(store_path, header, options.store, options.replace, options.when_locked);
    }

    const std::size_t per_chunk = writer->manifest().steps_per_chunk;
    const std::size_t total = run.step_count() - first_step;
    ConvertSummary summary;
    summary.steps_total = run.step_count();
    StepSource source(run, layout, options);
    if (options.append && options.ids == IdSource::track && first_step > 0) {
        source.resume_tracking(store::Store::open(store_path));
    }
    if (options.append && options.ids == IdSource::order && first_step > 0) {
        source.expect_count(writer->manifest().steps.back().particles);
    }
    ProgressBar bar("convert", total, options.progress);
    std::size_t next_step = first_step;
    std::size_t next_chunk = writer->next_chunk();
    const auto& w = *writer;
    // Each token is one chunk: read in order, built in parallel, listed in order.
    tbb::parallel_pipeline(
        std::max<std::size_t>(1, options.chunks_in_flight),
        tbb::make_filter<void, std::shared_ptr<Batch>>(
            tbb::filter_mode::serial_in_order,
            [&](tbb::flow_control& fc) -> std::shared_ptr<Batch> {
                if (next_step >= run.step_count()) {
                    fc.stop();
                    return nullptr;
                }
                auto b = std::make_shared<Batch>();
                b->number = next_chunk++;
                const auto end = std::min(run.step_count(), next_step + per_chunk);
                for (; next_step < end; ++next_step) {
                    bool changed = false;
                    b->steps.push_back(source.next(next_step, changed));
                    // The first step of an appended run stores its topology again: the
                    // previous one is not re-read.
                    b->topology_here.push_back(changed);
                }
                return b;
            }) &
            tbb::make_filter<std::shared_ptr<Batch>, std::shared_ptr<Batch>>(
                tbb::filter_mode::parallel,
                [&](std::shared_ptr<Batch> b) {
                    b->built = w.build(b->number, b->steps, b->topology_here);
                    return b;
                }) &
            tbb::make_filter<std::shared_ptr<Batch>, void>(
                tbb::filter_mode::serial_in_order, [&](const std::shared_ptr<Batch>& b) {
                    for (const auto& s : b->steps) {
                        summary.particles_written += s.particles.count();
                    }
                    summary.steps_written += b->steps.size();
                    ++summary.chunks_written;
                    b->steps.clear();
                    writer->commit(std::move(*b->built));
                    bar.advance(b->topology_here.size());
                }));
    if (options.ids == IdSource::track) {
        // Appended runs add to what the store's earlier conversions counted.
        const auto& t = source.tracking();
        const auto& before = writer->manifest().ids;
        const bool add = options.append;
        writer->set_tracking_stats(
            t.linked + (add ? before.linked : 0), t.ambiguous + (add ? before.ambiguous : 0),
            t.born + (add ? before.born : 0), t.ended + (add ? before.ended : 0));
    }
    writer->finish();
    bar.finish();
    const auto m = store::read_manifest(store_path);
    summary.stored_bytes = m.stored_bytes();
    summary.raw_bytes = m.raw_bytes();
    summary.ids = m.ids;
    summary.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return summary;
}

}  // namespace granary::convert
