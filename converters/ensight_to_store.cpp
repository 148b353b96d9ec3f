#include "converters/ensight_to_store.h"

#include <fmt/format.h>
#include <tbb/parallel_pipeline.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

#include "converters/step_reader.h"
#include "core/error.h"
#include "core/log.h"
#include "core/progress.h"
#include "formats/ensight/ensight_run.h"
#include "formats/store/store_reader.h"

namespace granary::convert {
namespace {

using ensight::EnsightRun;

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

// What a conversion takes from the run: where the particles are, their IDs, the columns.
struct Plan {
    std::optional<ParticlePart> particles;
    IdChoice ids;
    VariableLayout layout;
};

Plan plan_of(const EnsightRun& run, const std::filesystem::path& case_file,
             const ConvertOptions& o) {
    const bool measured = run.definition().measured.has_value();
    Plan plan;
    std::optional<ensight::Geometry> first;
    if (!measured || !o.particles.empty()) {
        first = run.load(0, {true, false, {}, false}).geometry;
        if (!first) {
            throw ValueError(
                fmt::format("'{}' has neither measured (particle) data nor a "
                            "geometry whose parts could hold particles",
                            case_file.string()));
        }
        plan.particles = choose_particle_part(*first, o.particles, measured);
    }
    if (plan.particles && measured) {
        log::warn("the run's measured data is not converted: the particles are {}",
                  plan.particles->description());
    }
    const IdOffer offer{&run.definition(), plan.particles.has_value(),
                        first && first->node_ids == ensight::IdMode::given};
    plan.ids = choose_ids(o.ids, o.id_variable, offer);
    const bool other_parts = first && first->parts.size() > 1;
    plan.layout = layout_of(run, plan.ids, plan.particles.has_value(), other_parts, o.store);
    return plan;
}

store::Manifest new_header(const std::filesystem::path& case_file, const EnsightRun& run,
                           const Plan& plan) {
    store::Manifest header;
    header.generator = fmt::format("granary {}", GRANARY_VERSION);
    header.source.path = std::filesystem::absolute(case_file).string();
    header.source.format = dialect_name(run.definition().dialect);
    header.source.encoding = encoding_name(run.encoding());
    if (plan.particles) {
        header.particle_part =
            store::ParticlePartInfo{plan.particles->number, plan.particles->name};
    }
    header.ids.source = id_source_name(plan.ids.source);
    header.ids.variable = plan.ids.variable;
    header.attributes = plan.layout.attributes;
    header.part_variables = plan.layout.part_variables;
    return header;
}

// --append: the store must have been made from this run, the same way.
void check_same_columns(const store::Manifest& m, const Plan& plan) {
    if (m.ids.source != id_source_name(plan.ids.source)) {
        throw ValueError(fmt::format("the store's IDs come from '{}', not '{}'", m.ids.source,
                                     id_source_name(plan.ids.source)));
    }
    const auto number = plan.particles ? plan.particles->number : 0;
    if (m.particle_part.has_value() != plan.particles.has_value() ||
        (m.particle_part && m.particle_part->number != number)) {
        throw ValueError("the store's particles come from another part of the run than these");
    }
    const auto& want = plan.layout.attributes;
    if (m.attributes.size() != want.size()) {
        throw ValueError("the run's particle variables differ from the store's");
    }
    for (std::size_t a = 0; a < want.size(); ++a) {
        if (m.attributes[a].name != want[a].name ||
            m.attributes[a].components != want[a].components) {
            throw ValueError(fmt::format("the run's variable '{}' does not match the store's '{}'",
                                         want[a].name, m.attributes[a].name));
        }
    }
}

void check_same_times(const store::Manifest& m, const EnsightRun& run, std::size_t first_step) {
    if (first_step > run.step_count()) {
        throw ValueError(
            fmt::format("the store has {} steps, the run only {}", first_step, run.step_count()));
    }
    for (std::size_t s = 0; s < first_step; ++s) {
        if (std::abs(m.steps[s].time - run.times()[s]) >
            1e-9 * std::max(1.0, std::abs(run.times()[s]))) {
            throw ValueError(
                fmt::format("step {}: the store's time {} is not the run's {}: not the same run", s,
                            m.steps[s].time, run.times()[s]));
        }
    }
}

struct Batch {
    std::size_t number = 0;
    std::vector<store::StepContent> steps;
    std::vector<bool> topology_here;
    std::optional<store::BuiltChunk> built;
};

// Steps next_step .. end - 1 as chunk `number`; next_step ends at `end`.
std::shared_ptr<Batch> read_batch(StepReader& reader, std::size_t number, std::size_t& next_step,
                                  std::size_t end) {
    auto b = std::make_shared<Batch>();
    b->number = number;
    for (; next_step < end; ++next_step) {
        bool changed = false;
        b->steps.push_back(reader.next(next_step, changed));
        // The first step of an appended run stores its topology again: the previous one is
        // not re-read.
        b->topology_here.push_back(changed);
    }
    return b;
}

// Each token is one chunk: read in order, built in parallel, listed in order.
void write_steps(const EnsightRun& run, StepReader& reader, store::StoreWriter& writer,
                 std::size_t first_step, const ConvertOptions& o, ConvertSummary& summary) {
    ProgressBar bar("convert", run.step_count() - first_step, o.progress);
    const std::size_t per_chunk = writer.manifest().steps_per_chunk;
    std::size_t next_step = first_step;
    std::size_t next_chunk = writer.next_chunk();
    const auto& w = writer;
    auto read = [&](tbb::flow_control& fc) -> std::shared_ptr<Batch> {
        if (next_step >= run.step_count()) {
            fc.stop();
            return nullptr;
        }
        const auto end = std::min(run.step_count(), next_step + per_chunk);
        return read_batch(reader, next_chunk++, next_step, end);
    };
    auto build = [&](std::shared_ptr<Batch> b) {
        b->built = w.build(b->number, b->steps, b->topology_here);
        return b;
    };
    auto commit = [&](const std::shared_ptr<Batch>& b) {
        for (const auto& s : b->steps) {
            summary.particles_written += s.particles.count();
        }
        summary.steps_written += b->steps.size();
        ++summary.chunks_written;
        b->steps.clear();
        writer.commit(std::move(*b->built));
        bar.advance(b->topology_here.size());
    };
    using B = std::shared_ptr<Batch>;
    tbb::parallel_pipeline(
        std::max<std::size_t>(1, o.chunks_in_flight),
        tbb::make_filter<void, B>(tbb::filter_mode::serial_in_order, read) &
            tbb::make_filter<B, B>(tbb::filter_mode::parallel, build) &
            tbb::make_filter<B, void>(tbb::filter_mode::serial_in_order, commit));
    bar.finish();
}

// Appended runs add to what the store's earlier conversions counted.
void record_tracking(store::StoreWriter& writer, const IdResolver& ids, bool append) {
    const auto& t = ids.tracking();
    const auto& before = writer.manifest().ids;
    writer.set_tracking_stats(
        t.linked + (append ? before.linked : 0), t.ambiguous + (append ? before.ambiguous : 0),
        t.born + (append ? before.born : 0), t.ended + (append ? before.ended : 0),
        t.expected_wrong + (append ? before.expected_wrong : 0.0));
}

store::StoreWriter open_writer(const std::filesystem::path& case_file,
                               const std::filesystem::path& store_path, const EnsightRun& run,
                               const Plan& plan, const ConvertOptions& o) {
    if (!o.append) {
        return store::StoreWriter(store_path, new_header(case_file, run, plan), o.store, o.replace,
                                  o.when_locked);
    }
    auto writer = store::StoreWriter::append(store_path, o.when_locked);
    check_same_columns(writer.manifest(), plan);
    check_same_times(writer.manifest(), run, writer.next_step());
    return writer;
}

}  // namespace

ConvertSummary convert_ensight(const std::filesystem::path& case_file,
                               const std::filesystem::path& store_path,
                               const ConvertOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    const auto run = EnsightRun::open(case_file);
    const auto plan = plan_of(run, case_file, options);
    auto writer = open_writer(case_file, store_path, run, plan, options);
    const std::size_t first_step = options.append ? writer.next_step() : 0;
    IdResolver ids(plan.ids, options.tracker);
    StepReader reader(run, plan.layout, plan.particles, ids);
    if (options.append && first_step > 0 && plan.ids.source == IdSource::track) {
        reader.resume_tracking(store::Store::open(store_path));
    }
    if (options.append && first_step > 0 && plan.ids.source == IdSource::order) {
        ids.expect_count(writer.manifest().steps.back().particles);
    }
    ConvertSummary summary;
    summary.steps_total = run.step_count();
    write_steps(run, reader, writer, first_step, options, summary);
    if (plan.ids.source == IdSource::track) {
        record_tracking(writer, ids, options.append);
    }
    writer.finish();
    const auto m = store::read_manifest(store_path);
    summary.stored_bytes = m.stored_bytes();
    summary.raw_bytes = m.raw_bytes();
    summary.ids = m.ids;
    summary.id_variable_by_name = plan.ids.by_name;
    summary.particle_part = plan.particles;
    summary.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return summary;
}

}  // namespace granary::convert
